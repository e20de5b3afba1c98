#include "hal/sim/frames.hpp"

#include <stdexcept>
#include <string>

namespace vigil::sim {

void check_frame_size(const char* who, int width, int height, int cam_width, int cam_height) {
  if (width != cam_width || height != cam_height)
    throw std::invalid_argument(std::string(who) + ": frame is " + std::to_string(width) + "x" +
                                std::to_string(height) + ", camera is " +
                                std::to_string(cam_width) + "x" + std::to_string(cam_height));
}

void check_frame_span(const char* who, std::size_t got, std::size_t want, const char* name) {
  if (got != want)
    throw std::invalid_argument(std::string(who) + ": out." + name + " has " + std::to_string(got) +
                                " elements, expected width*height = " + std::to_string(want));
}

}  // namespace vigil::sim
