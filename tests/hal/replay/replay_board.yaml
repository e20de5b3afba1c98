# Test board: the simulated host board (boards/sim-host/board.yaml) with backend replay, so that
# vigil-cam replays a recording (--camera DIR/<id>/camera.yaml) with the same capacities.
# Schema: boards/README.md.
format_version: 1
name: replay-host-test
backend: replay
ring_buffers: 4
cpu_affinity: []
max_datagram: 1472
capacities:
  pmd: {max_objects: 64, max_unseen_objects: 160, max_pixels_per_object: 19200, max_hull_vertices: 64}
  colour: {max_objects: 32, max_unseen_objects: 16, max_pixels_per_object: 65536, max_hull_vertices: 64}
