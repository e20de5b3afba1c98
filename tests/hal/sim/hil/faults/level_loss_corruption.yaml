# HIL faults: 1% of the camera datagrams lost and 1% corrupted (one bit flipped), every camera;
# pmd1 changed from level 3 to 2 at t = 4 s and to 4 at t = 9 s, pmd2 from 5 to 3 at t = 6 s
# (the runner rewrites the gateway's configuration and sends it SIGHUP).
seed: 7
datagrams:
  - {camera: all, drop: 0.01, corrupt: 0.01}
levels:
  - {camera: pmd1, at_s: 4, level: 2}
  - {camera: pmd2, at_s: 6, level: 3}
  - {camera: pmd1, at_s: 9, level: 4}
