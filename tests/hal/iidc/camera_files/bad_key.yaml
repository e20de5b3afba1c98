iidc:
  guid: "0x00b09d0100a01b2c"
  fsp: 30
