datagrams:
  - {camera: all, drop: 1.5}
