# Simulated host board: the camera firmware on a Linux PC, capturing from the simulated workcell
# (hal/sim). Schema: boards/README.md. The capacities fit the demo scenario
# (hal/sim/scenarios/demo.yaml) with margin, as tests/hal/board/oracle_board_fits_demo.cpp
# checks (the figures below are its measurements over the 20 s run).
format_version: 1
name: sim-host
backend: sim
ring_buffers: 4
cpu_affinity: []  # no pinning: the host shares its cores with the simulator and the gateway
max_datagram: 1472
capacities:
  # PMD 160x120. Demo: <= 21 detected objects (41 with a background learned from 24 frames
  # only: noise components), <= 91 unseen (invalid-depth) regions, largest object 7,436
  # pixels, largest silhouette 27 corners. An object may cover the whole image.
  pmd: {max_objects: 64, max_unseen_objects: 160, max_pixels_per_object: 19200, max_hull_vertices: 64}
  # Colour 640x480. Demo: <= 7 detected objects, largest 23,780 pixels (robot and objects
  # together cover at most 39,907 pixels of one camera), largest silhouette 30 corners.
  colour: {max_objects: 32, max_unseen_objects: 16, max_pixels_per_object: 65536, max_hull_vertices: 64}
