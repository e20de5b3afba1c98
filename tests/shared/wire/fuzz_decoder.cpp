// libFuzzer target for every piece of the wire protocol that reads untrusted bytes. Built by
// run_fuzz.sh with clang++ -fsanitize=fuzzer,address,undefined (not by CMake). Besides "no
// crash, no sanitizer report" it checks, and traps on violation:
//  - decode_* and validate_payload() agree on every input;
//  - a payload that decodes re-encodes to exactly the same bytes (one encoding per value);
//  - every datagram an endpoint sees is counted exactly once (stored, delivered or a fault);
//  - a delivered message's payload validates, and sequence numbers of deliveries increase.
// Input: byte 0 selects the mode (see LLVMFuzzerTestOneInput). With -DVIGIL_WIRE_FUZZ_SEEDS the
// file instead builds a seed writer: `seeds DIR` writes valid encoded inputs for every mode.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <limits>
#include <memory>
#include <new>
#include <span>
#include <vector>

#include "shared/wire/crc32c.hpp"
#include "shared/wire/payload.hpp"
#include "shared/wire/receiver.hpp"
#include "shared/wire/sequence.hpp"

namespace {

using namespace vigil::wire;

#define FUZZ_CHECK(c)                                                           \
  do {                                                                          \
    if (!(c)) {                                                                 \
      std::fprintf(stderr, "fuzz check failed: %s at line %d\n", #c, __LINE__); \
      __builtin_trap();                                                         \
    }                                                                           \
  } while (0)

constexpr PayloadType kTypes[] = {
    PayloadType::kRawImage,      PayloadType::kSegmentationImage,   PayloadType::kObjectPixels,
    PayloadType::kObjectPoints,  PayloadType::kHullVertices,        PayloadType::kMinimumDistance,
    PayloadType::kCameraStatus,  PayloadType::kRobotState,          PayloadType::kConfiguration,
    PayloadType::kTimeReference, PayloadType::kForegroundThresholds};

Limits fuzz_limits() {
  Limits l;
  l.max_width = 128;
  l.max_height = 128;
  l.max_objects = 32;
  l.max_points_per_object = 1024;
  l.max_total_points = 4096;
  l.max_joints = 16;
  return l;
}

// Decode outputs, sized to the limits so that capacity errors come from the limits alone.
struct Outputs {
  std::array<float, 128 * 128> range;
  std::array<std::uint8_t, 128 * 128> valid, mask;
  std::array<ObjectEntry, 32> objects;
  std::array<PixelSample, 4096> pixels;
  std::array<Point3f, 4096> points;
  std::array<double, 16> joints;
  std::array<std::byte, 200000> reencoded;
};
Outputs& outputs() {
  static Outputs* o = new Outputs();
  return *o;
}

// decode_* for `type`; on success re-encodes into o.reencoded and returns its size in `size`.
Error decode_and_reencode(PayloadType type, std::span<const std::byte> p, std::size_t& size) {
  Outputs& o = outputs();
  const Limits l = fuzz_limits();
  Result<std::size_t> r;
  Error e = Error::kOk;
  switch (type) {
    case PayloadType::kRawImage: {
      RawImageInfo i;
      e = decode_raw_image(p, l, i, o.range, o.valid, o.mask);
      if (e != Error::kOk) break;
      const std::size_t n = std::size_t{i.width} * i.height;
      r = i.frame.camera == CameraKind::kDepth
              ? encode_raw_depth(i, std::span(o.range).first(n), std::span(o.valid).first(n),
                                 o.reencoded)
              : encode_raw_colour(i, std::span(o.mask).first(n), o.reencoded);
      break;
    }
    case PayloadType::kSegmentationImage: {
      SegmentationInfo i;
      e = decode_segmentation(p, l, i, o.mask, o.range, o.valid);
      if (e != Error::kOk) break;
      const std::size_t n = std::size_t{i.width} * i.height;
      const bool depth = i.frame.camera == CameraKind::kDepth;
      r = encode_segmentation(i, std::span(o.mask).first(n),
                              std::span(o.range).first(depth ? n : 0),
                              std::span(o.valid).first(depth ? n : 0), o.reencoded);
      break;
    }
    case PayloadType::kObjectPixels: {
      ObjectPixelsInfo i;
      e = decode_object_pixels(p, l, i, o.objects, o.pixels);
      if (e != Error::kOk) break;
      r = encode_object_pixels(i.frame, i.width, i.height,
                               std::span(o.objects).first(i.object_count),
                               std::span(o.pixels).first(i.total_count), o.reencoded);
      break;
    }
    case PayloadType::kObjectPoints:
    case PayloadType::kHullVertices: {
      ObjectPointsInfo i;
      e = type == PayloadType::kObjectPoints ? decode_object_points(p, l, i, o.objects, o.points)
                                             : decode_hull_vertices(p, l, i, o.objects, o.points);
      if (e != Error::kOk) break;
      r = encode_object_points(i.frame, std::span(o.objects).first(i.object_count),
                               std::span(o.points).first(i.total_count), o.reencoded);
      break;
    }
    case PayloadType::kForegroundThresholds: {
      ThresholdsInfo i;
      e = decode_thresholds(p, l, i, {});  // validate, then copy exactly width x height
      if (e != Error::kOk) break;
      const auto t = std::span(o.range).first(std::size_t{i.width} * i.height);
      e = decode_thresholds(p, l, i, t);
      if (e == Error::kOk) r = encode_thresholds(i, t, o.reencoded);
      break;
    }
    case PayloadType::kMinimumDistance: {
      MinimumDistance d;
      e = decode_minimum_distance(p, d);
      if (e == Error::kOk) r = encode_minimum_distance(d, o.reencoded);
      break;
    }
    case PayloadType::kCameraStatus: {
      CameraStatus s;
      e = decode_camera_status(p, s);
      if (e == Error::kOk) r = encode_camera_status(s, o.reencoded);
      break;
    }
    case PayloadType::kRobotState: {
      RobotStateInfo i;
      e = decode_robot_state(p, l, i, o.joints);
      if (e == Error::kOk)
        r = encode_robot_state(i, std::span(o.joints).first(i.joint_count), o.reencoded);
      break;
    }
    case PayloadType::kConfiguration: {
      Configuration c;
      e = decode_configuration(p, c);
      if (e == Error::kOk) r = encode_configuration(c, o.reencoded);
      break;
    }
    case PayloadType::kTimeReference: {
      TimeReference t;
      e = decode_time_reference(p, t);
      if (e == Error::kOk) r = encode_time_reference(t, o.reencoded);
      break;
    }
  }
  if (e == Error::kOk) {
    FUZZ_CHECK(r.ok());
    size = r.value;
  }
  return e;
}

void check_payload(PayloadType type, std::span<const std::byte> p) {
  std::size_t size = 0;
  const Error d = decode_and_reencode(type, p, size);
  FUZZ_CHECK(d == validate_payload(type, p, fuzz_limits()));
  if (d == Error::kOk) {
    FUZZ_CHECK(size == p.size());
    FUZZ_CHECK(std::memcmp(outputs().reencoded.data(), p.data(), size) == 0);
  }
}

using FuzzEndpoint = FixedEndpoint<64 * 1024, 128>;

struct Feeder {
  std::unique_ptr<FuzzEndpoint> ep;
  std::uint64_t now = 1000000000;
  bool delivered = false;
  std::uint32_t last_session = 0, last_seq = 0;

  Feeder() {
    EndpointConfig c;
    c.own_id = 0;
    c.expected_source = 3;
    c.allowed_types = ~std::uint64_t{0};
    c.max_datagram = kDefaultMaxDatagram;
    c.max_send_age_ns = 0;  // timestamps are fuzzed: keep the delay check out of the way
    c.reassembly_timeout_ns = 50000000;
    c.limits = fuzz_limits();
    ep = std::make_unique<FuzzEndpoint>(c);
  }
  ~Feeder() {
    const LinkStats& s = ep->stats();
    FUZZ_CHECK(s.datagrams == s.fragments_stored + s.messages_accepted + s.rejected());
  }

  void feed(std::span<const std::byte> d) {
    now += 100000;  // 0.1 ms per datagram: 128 fragments stay inside the reassembly timeout
    const Reception r = ep->receive(d, now);
    if (!r.message) return;
    FUZZ_CHECK(r.fault == Fault::kNone);
    FUZZ_CHECK(r.header.source == 3);
    FUZZ_CHECK(r.payload.size() == r.header.payload_length);
    FUZZ_CHECK(validate_payload(r.header.type, r.payload, fuzz_limits()) == Error::kOk);
    if (delivered && r.header.session == last_session) {
      FUZZ_CHECK(sequence_newer(r.header.sequence, last_seq));
    }
    delivered = true;
    last_session = r.header.session;
    last_seq = r.header.sequence;
  }
};

void fix_fragment_crc(std::span<std::byte> d) {
  if (d.size() < kFragmentHeaderSize) return;
  // A single-fragment datagram carries a whole message: fix its CRC too.
  const std::span<std::byte> m = d.subspan(kFragmentHeaderSize);
  if (m.size() >= kMessageHeaderSize) {
    Crc32c c;
    c.update(m.first(msg_layout::kCrc));
    c.update(m.subspan(kMessageHeaderSize));
    store_u32(m.data() + msg_layout::kCrc, c.value());
  }
  Crc32c c;
  c.update(d.first(frag_layout::kCrc));
  c.update(d.subspan(kFragmentHeaderSize));
  store_u32(d.data() + frag_layout::kCrc, c.value());
}

// Splits `in` into datagrams, each prefixed by a 2-byte little-endian length.
template <typename F>
void for_each_datagram(std::span<const std::byte> in, F f) {
  while (in.size() >= 2) {
    const std::size_t n = std::min<std::size_t>(load_u16(in.data()), in.size() - 2);
    f(in.subspan(2, n));
    in = in.subspan(2 + n);
  }
}

}  // namespace

// Modes (byte 0 % 3):
//  0: a stream of raw datagrams (2-byte length prefixes) through an endpoint;
//  1: byte 1 picks a payload type, bytes 2..3 a datagram size, the rest is the payload: it is
//     decoded directly, then sealed into a message, fragmented and received;
//  2: like 0, but each datagram's CRCs are recomputed first, so that the checks behind the CRC
//     (geometry, reassembly, sequence, session) are reached.
// Every input is also handed to parse_fragment, open_message and every payload decoder as is.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::byte> in(reinterpret_cast<const std::byte*>(data), size);
  {
    FragmentHeader fh;
    std::span<const std::byte> slice;
    if (parse_fragment(in, fh, slice) == Error::kOk) {
      FUZZ_CHECK(slice.size() == fh.data_length() &&
                 fh.offset() + slice.size() <= fh.message_length);
    }
    MessageHeader mh;
    if (open_message(in, mh) == Error::kOk)
      FUZZ_CHECK(mh.payload_length + kMessageHeaderSize == size);
    for (PayloadType t : kTypes)
      check_payload(t, in);
  }
  if (size < 1) return 0;
  const unsigned mode = std::to_integer<unsigned>(in[0]) % 3;
  const std::span<const std::byte> rest = in.subspan(1);
  Feeder feeder;
  if (mode == 0) {
    for_each_datagram(rest, [&](std::span<const std::byte> d) { feeder.feed(d); });
  } else if (mode == 2) {
    static std::array<std::byte, 65536 + 2> buf;
    for_each_datagram(rest, [&](std::span<const std::byte> d) {
      std::memcpy(buf.data(), d.data(), d.size());
      const std::span<std::byte> b = std::span(buf).first(d.size());
      fix_fragment_crc(b);
      feeder.feed(b);
    });
  } else if (rest.size() >= 3) {
    const PayloadType type = kTypes[std::to_integer<unsigned>(rest[0]) % std::size(kTypes)];
    const std::size_t max_datagram = 33 + load_u16(rest.data() + 1) % 1440;
    const std::span<const std::byte> payload = rest.subspan(3);
    check_payload(type, payload);
    static std::array<std::byte, 70000> msg;
    static std::array<std::byte, kDefaultMaxDatagram> dg;
    if (payload.size() + kMessageHeaderSize > msg.size()) return 0;
    std::memcpy(payload_area(msg).data(), payload.data(), payload.size());
    Sender s(3, 7, 0xFFFFFFFEu);
    for (int rep = 0; rep < 2; ++rep) {  // twice: the second must count as a new message
      const Result<std::size_t> m = s.seal(type, 0, 5, 6, msg, payload.size());
      FUZZ_CHECK(m.ok());
      const std::size_t n = fragment_count(m.value, max_datagram);
      for (std::size_t i = n; i-- > 0;) {
        const Result<std::size_t> d =
            write_fragment(std::span(msg).first(m.value), i, max_datagram, dg);
        FUZZ_CHECK(d.ok());
        feeder.feed(std::span(dg).first(d.value));
      }
    }
    const bool valid = validate_payload(type, payload, fuzz_limits()) == Error::kOk;
    const std::size_t n = fragment_count(kMessageHeaderSize + payload.size(), max_datagram);
    const bool fits = n >= 1 && n <= 128 && kMessageHeaderSize + payload.size() <= 64 * 1024;
    FUZZ_CHECK(feeder.ep->stats().messages_accepted == (valid && fits ? 2u : 0u));
  }
  return 0;
}

#ifdef VIGIL_WIRE_FUZZ_SEEDS
#include <cstdio>
#include <string>

// Writes one seed file per valid input shape into argv[1].
int main(int argc, char** argv) {
  if (argc != 2) return 2;
  int count = 0;
  auto write = [&](const std::vector<std::byte>& b) {
    // Each seed must pass the target's own checks (valid mode-1 payloads must be delivered).
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(b.data()), b.size());
    const std::string path = std::string(argv[1]) + "/seed" + std::to_string(count++);
    FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr) return;
    std::fwrite(b.data(), 1, b.size(), f);
    std::fclose(f);
  };
  std::vector<std::byte> buf(70000);
  auto payload_seed = [&](unsigned type_index, std::size_t n) {
    std::vector<std::byte> s = {std::byte{1}, static_cast<std::byte>(type_index), std::byte{0xA0},
                                std::byte{0x05}};  // mode 1, datagram 33+1440
    s.insert(s.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
    write(s);
    // The bare payload too (decoders on the raw input).
    write(std::vector<std::byte>(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n)));
  };
  const std::size_t n = 10 * 6;
  std::vector<float> range(n, 1.25f);
  std::vector<std::uint8_t> valid(n, 1), mask(n, 0);
  valid[3] = 0;
  range[3] = 0.0f;
  mask[7] = 1;
  RawImageInfo ri;
  ri.width = 10;
  ri.height = 6;
  payload_seed(0, encode_raw_depth(ri, range, valid, buf).value);
  SegmentationInfo si;
  si.width = 10;
  si.height = 6;
  payload_seed(1, encode_segmentation(si, mask, range, valid, buf).value);
  FrameInfo f;
  const ObjectEntry objects[] = {{2, ObjectKind::kDetected, 0}, {1, ObjectKind::kUnseen, 0}};
  const PixelSample px[] = {{1, 2, 1.0f}, {3, 4, 2.0f}, {5, 5, 0.0f}};
  payload_seed(2, encode_object_pixels(f, 10, 6, objects, px, buf).value);
  const Point3f pts[] = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}};
  payload_seed(3, encode_object_points(f, objects, pts, buf).value);
  payload_seed(4, encode_hull_vertices(f, objects, pts, buf).value);
  MinimumDistance md;
  md.distance = 0.75f;
  md.detected_distance = 0.75f;
  payload_seed(5, encode_minimum_distance(md, buf).value);
  CameraStatus st;
  st.workcell_digest = 0xF0A0AE12u;  // the 40-byte layout; the 36- and 32-byte ones: prefixes
  st.calibration_digest = 0x1234ABCDu;
  payload_seed(6, encode_camera_status(st, buf).value);
  const double q[] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  payload_seed(7, encode_robot_state(RobotStateInfo{}, q, buf).value);
  Configuration c;
  c.config_id = 1;
  payload_seed(8, encode_configuration(c, buf).value);
  payload_seed(9, encode_time_reference(TimeReference{}, buf).value);
  const std::vector<float> thresholds{0.5f,   1.0f, std::numeric_limits<float>::infinity(),
                                      -0.25f, 2.0f, 3.0f};
  payload_seed(10, encode_thresholds({1, 3, 2}, thresholds, buf).value);

  // Datagram streams (modes 0 and 2): a 3-fragment raw image and two small messages.
  std::vector<std::byte> msg(kMessageHeaderSize + raw_image_size(CameraKind::kDepth, 10, 6));
  Sender s(3, 7);
  const std::size_t p = encode_raw_depth(ri, range, valid, payload_area(msg)).value;
  const std::size_t m = s.seal(PayloadType::kRawImage, 0, 5, 6, msg, p).value;
  for (std::byte mode : {std::byte{0}, std::byte{2}}) {
    std::vector<std::byte> stream = {mode};
    for (std::size_t i = 0; i < fragment_count(m, 150); ++i) {
      std::vector<std::byte> d(150);
      const std::size_t len = write_fragment(std::span(msg).first(m), i, 150, d).value;
      stream.push_back(static_cast<std::byte>(len & 0xFF));
      stream.push_back(static_cast<std::byte>(len >> 8));
      stream.insert(stream.end(), d.begin(), d.begin() + static_cast<std::ptrdiff_t>(len));
    }
    for (int k = 0; k < 2; ++k) {
      std::vector<std::byte> small(kMessageHeaderSize + kMinimumDistanceSize), d(200);
      encode_minimum_distance(md, payload_area(small));
      const std::size_t sm =
          s.seal(PayloadType::kMinimumDistance, 0, 7, 8, small, kMinimumDistanceSize).value;
      const std::size_t len = write_fragment(std::span(small).first(sm), 0, 200, d).value;
      stream.push_back(static_cast<std::byte>(len & 0xFF));
      stream.push_back(static_cast<std::byte>(len >> 8));
      stream.insert(stream.end(), d.begin(), d.begin() + static_cast<std::ptrdiff_t>(len));
    }
    write(stream);
  }
  std::printf("wrote %d seeds to %s\n", count, argv[1]);
  return 0;
}
#endif
