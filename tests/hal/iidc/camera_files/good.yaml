# The iidc block of a colour camera file (the rest of a camera file is not read by the probe).
iidc: {guid: "0x00b09d0100a01b2c", mode: format7_0_raw8, fps: 30}
