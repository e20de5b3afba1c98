#pragma once
// The camera's message of each processing level (paper, Table I): turns a FrameResult, and for
// levels 0 and 1 the frame itself, into the wire payload of PROTOCOL.md section 5, type number =
// level. Scratch for the level-1 mask and the sanitised validity plane is taken at construction.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "shared/camera/camera_model.hpp"
#include "shared/pipeline/camera_pipeline.hpp"
#include "shared/wire/error.hpp"
#include "shared/wire/message.hpp"
#include "shared/wire/payload_image.hpp"

namespace vigil::pipeline {

struct EncodedPayload {
  wire::PayloadType type = wire::PayloadType::kRawImage;
  std::size_t size = 0;
};

// Largest payload the given level can produce for this camera and these capacities (the
// message buffer is sized from it at start-up). Levels 2 and 3 count every object pixel once
// (a pixel belongs to at most one object) and at most max_objects + max_unseen_objects
// entries; level 4 at most 2 * (max_hull_vertices + 4) vertices per object.
std::size_t max_level_payload(cam::SensorType type, int width, int height,
                              const PipelineCapacity& capacity, int level);
// The largest over all levels (the level may change at run time).
std::size_t max_payload(cam::SensorType type, int width, int height,
                        const PipelineCapacity& capacity);

class LevelEncoder {
 public:
  // Throws std::invalid_argument for a non-positive size or one above 65535.
  LevelEncoder(int width, int height);

  // Encodes result.level's payload into out. Depth frames: invalid pixels, and pixels flagged
  // valid whose range is not finite and positive (or, with an amplitude image, whose amplitude is
  // not finite and >= 0), go out as invalid (range and amplitude 0). A depth frame with an
  // amplitude image sends it (levels 0, 1: the plane; 2, 3: result.amplitude per pixel), one
  // without sends none. kBadArgument when the result is not ok or the frame's shape differs;
  // kNoSpace when out is too small. No heap.
  wire::Result<EncodedPayload> encode(const FrameResult& result, const DepthFrame& frame,
                                      std::span<std::byte> out);
  wire::Result<EncodedPayload> encode(const FrameResult& result, const BayerFrame& frame,
                                      wire::BayerPattern pattern, std::span<std::byte> out);

 private:
  wire::Result<EncodedPayload> encode_objects(const FrameResult& result,
                                              std::span<std::byte> out) const;
  void sanitise(const DepthFrame& frame);

  int width_ = 0;
  int height_ = 0;
  std::vector<std::uint8_t> mask_;   // level 1: 1 where foreground
  std::vector<std::uint8_t> valid_;  // depth: 1 where a usable measurement
};

}  // namespace vigil::pipeline
