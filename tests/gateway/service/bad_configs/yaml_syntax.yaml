listen: 127.0.0.1:0
cycle_s: [0.01
