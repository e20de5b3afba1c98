# HIL fault: the vigil-cam process of pmd1 is killed (SIGKILL) at t = 6 s.
cameras:
  - {id: pmd1, kill_at_s: 6}
