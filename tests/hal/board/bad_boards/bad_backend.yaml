# expect: bad_backend.yaml:4: backend: expected one of sim, replay, iidc, pmd; got 'v4l2'
format_version: 1
name: webcam
backend: v4l2
ring_buffers: 4
capacities:
  colour: {max_objects: 8, max_unseen_objects: 8, max_pixels_per_object: 4096, max_hull_vertices: 16}
