#include "shared/wire/payload.hpp"

namespace vigil::wire {

Error validate_payload(PayloadType type, std::span<const std::byte> payload, const Limits& limits) {
  switch (type) {
    case PayloadType::kRawImage: {
      RawImageInfo info;
      return detail::decode_raw_image(payload, limits, info, {}, {}, {}, {}, false);
    }
    case PayloadType::kSegmentationImage: {
      SegmentationInfo info;
      return detail::decode_segmentation(payload, limits, info, {}, {}, {}, {}, false);
    }
    case PayloadType::kObjectPixels: {
      ObjectPixelsInfo info;
      return detail::decode_object_pixels(payload, limits, info, {}, {}, {}, false);
    }
    case PayloadType::kObjectPoints:
    case PayloadType::kHullVertices: {
      ObjectPointsInfo info;
      return detail::decode_point_lists(payload, limits, info, {}, {}, {},
                                        type == PayloadType::kObjectPoints, false);
    }
    case PayloadType::kMinimumDistance: {
      MinimumDistance d;
      return decode_minimum_distance(payload, d);
    }
    case PayloadType::kForegroundThresholds: {
      ThresholdsInfo info;
      return decode_thresholds(payload, limits, info, {});
    }
    case PayloadType::kCameraStatus: {
      CameraStatus s;
      return decode_camera_status(payload, s);
    }
    case PayloadType::kRobotState: {
      RobotStateInfo info;
      return detail::decode_robot_state(payload, limits, info, {}, false);
    }
    case PayloadType::kConfiguration: {
      Configuration c;
      return decode_configuration(payload, c);
    }
    case PayloadType::kTimeReference: {
      TimeReference t;
      return decode_time_reference(payload, t);
    }
  }
  return Error::kUnknownType;
}

}  // namespace vigil::wire
