# expect: quoted_number.yaml:5: ring_buffers: expected an integer, got the quoted string '4'
format_version: 1
name: quoted
backend: sim
ring_buffers: "4"
capacities:
  pmd: {max_objects: 8, max_unseen_objects: 8, max_pixels_per_object: 19200, max_hull_vertices: 16}
