# Completion (issue 4): per camera, the per-image steps its processing level left, with the same
# shared/pipeline code the cameras run, ending in the camera's occupancy (gateway/fusion).
vigil_add_library(vigil_gateway_completion SOURCES camera_completer.cpp
                  DEPS vigil_pipeline vigil_geometry vigil_camera vigil_robot vigil_wire)
