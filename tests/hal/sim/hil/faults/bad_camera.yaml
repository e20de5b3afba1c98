cameras:
  - {id: pmd9, kill_at_s: 1}
