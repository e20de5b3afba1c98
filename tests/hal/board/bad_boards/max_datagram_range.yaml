# expect: max_datagram_range.yaml:6: max_datagram: must be in [576, 65507], got 70000
format_version: 1
name: jumbo
backend: sim
ring_buffers: 4
max_datagram: 70000
capacities:
  pmd: {max_objects: 8, max_unseen_objects: 8, max_pixels_per_object: 19200, max_hull_vertices: 16}
