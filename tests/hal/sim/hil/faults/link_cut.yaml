# HIL fault: the controller link (SLCAN) is cut at t = 6 s, in both directions.
controller_link: {cut_at_s: 6}
