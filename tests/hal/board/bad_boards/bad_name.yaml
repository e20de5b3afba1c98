# expect: bad_name.yaml:3: name: 'sim host' is not a valid board name
format_version: 1
name: sim host
backend: sim
ring_buffers: 4
capacities:
  pmd: {max_objects: 8, max_unseen_objects: 8, max_pixels_per_object: 19200, max_hull_vertices: 16}
