// Capture through the fake device's juju-like ring: zero-copy frames, timeouts, ring bookkeeping
// (kNoBuffer, out-of-order enqueue, foreign frames), the freshest-frame policy, lost frames from
// timestamp gaps, corrupt frames, device errors, capture_ns on the HAL clock and the order of
// the teardown.
#include <gtest/gtest.h>

#include <algorithm>

#include "tests/hal/iidc/iidc_rig.hpp"

namespace vigil::hal::test {
namespace {

// Dequeues and checks kOk; returns the frame.
Frame& get(IidcFrameSource& src, std::uint64_t timeout_ns = 100 * kMs) {
  const CaptureResult r = src.dequeue(timeout_ns);
  EXPECT_EQ(r.status, CaptureStatus::kOk) << src.last_error();
  static Frame none;
  return r.frame != nullptr ? *r.frame : none;
}

TEST(IidcCapture, FramesPointIntoTheDeviceBuffers) {
  Rig rig;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  ASSERT_TRUE(rig.bus->produce());
  Frame& f = get(*src);
  ASSERT_EQ(f.bayer.size(), 640u * 480u);
  EXPECT_EQ(f.kind, FrameKind::kBayer);
  EXPECT_EQ(f.width, 640);
  EXPECT_EQ(f.height, 480);
  EXPECT_EQ(f.pattern, BayerPattern::kGbrg);
  ASSERT_GE(f.slot, 0);
  EXPECT_EQ(f.bayer.data(), rig.bus->images[static_cast<std::size_t>(f.slot)].data());  // no copy
  EXPECT_EQ(FakeBus::number_in(f.bayer.data()), 0u);
  EXPECT_EQ(f.sequence, 0u);
  EXPECT_EQ(f.flags, 0u);
  EXPECT_EQ(src->stats().captured, 1u);
  src->enqueue(f);
  EXPECT_EQ(rig.bus->queued.size(), 4u);  // all back with the device
}

TEST(IidcCapture, TimeoutWaitsOnTheCaptureDescriptor) {
  Rig rig;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  const std::uint64_t t0 = rig.bus->clock.t;
  EXPECT_EQ(src->dequeue(50 * kMs + 1).status, CaptureStatus::kTimeout);
  ASSERT_EQ(rig.bus->waits_ms.size(), 1u);
  EXPECT_EQ(rig.bus->waits_ms[0], 51);  // rounded up: never returns before the timeout
  EXPECT_EQ(rig.bus->clock.t - t0, 51 * kMs);
  // Zero timeout: a poll of the ring, no wait.
  EXPECT_EQ(src->dequeue(0).status, CaptureStatus::kTimeout);
  EXPECT_EQ(rig.bus->waits_ms.size(), 1u);
}

TEST(IidcCapture, FrameArrivingDuringTheWaitIsDelivered) {
  Rig rig;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  rig.bus->arrivals_on_wait = 1;
  Frame& f = get(*src, 100 * kMs);
  EXPECT_EQ(FakeBus::number_in(f.bayer.data()), 0u);
  EXPECT_EQ(rig.bus->waits_ms.size(), 1u);
}

TEST(IidcCapture, EveryBufferLentGivesNoBufferUntilOneComesBack) {
  Rig rig;
  rig.options.skip_to_latest = false;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  Frame* lent[4];
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(rig.bus->produce());
    lent[i] = &get(*src);
  }
  ASSERT_TRUE(rig.bus->produce() == false);  // the camera finds no buffer: lost
  const CaptureResult r = src->dequeue(10 * kMs);
  EXPECT_EQ(r.status, CaptureStatus::kNoBuffer);
  EXPECT_NE(src->last_error().find("4 lent, 0 returned"), std::string_view::npos)
      << src->last_error();
  EXPECT_TRUE(rig.bus->waits_ms.empty());  // refused at once, no wait
  src->enqueue(*lent[0]);
  ASSERT_TRUE(rig.bus->produce());
  Frame& f = get(*src);
  EXPECT_EQ(FakeBus::number_in(f.bayer.data()), 5u);
  for (int i = 1; i < 4; ++i)
    src->enqueue(*lent[i]);
  src->enqueue(f);
  EXPECT_EQ(rig.bus->mismatched, 0u);
}

TEST(IidcCapture, TheFakeModelsJujuOutOfOrderRefill) {
  // The hazard the source guards against: queue buffer 1 before buffer 0 and juju hands out
  // buffer 0 holding nothing new (the pixels went into buffer 1).
  FakeBus bus;
  bus.typical_camera();
  FakeIidcDevice dev(std::shared_ptr<FakeBus>(&bus, [](FakeBus*) {}));
  dev.set_mode(DC1394_VIDEO_MODE_640x480_MONO8);
  dev.capture_setup(2, DC1394_CAPTURE_FLAGS_DEFAULT);
  dev.set_transmission(DC1394_ON);
  dc1394video_frame_t* a = nullptr;
  dc1394video_frame_t* b = nullptr;
  bus.produce();
  bus.produce();
  dev.dequeue(DC1394_CAPTURE_POLICY_POLL, a);
  dev.dequeue(DC1394_CAPTURE_POLICY_POLL, b);
  ASSERT_TRUE(a && b);
  dev.enqueue(b);  // out of ring order
  dev.enqueue(a);
  bus.produce();
  dc1394video_frame_t* c = nullptr;
  dev.dequeue(DC1394_CAPTURE_POLICY_POLL, c);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->id, 0u);
  EXPECT_NE(FakeBus::number_in(c->image), 2u);  // frame 2 is in buffer 1
  EXPECT_EQ(bus.mismatched, 1u);
}

TEST(IidcCapture, OutOfOrderEnqueueReachesTheDeviceInRingOrder) {
  Rig rig;
  rig.options.skip_to_latest = false;
  rig.bus->log_frames = true;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  std::uint32_t expected = 0;
  for (int round = 0; round < 5; ++round) {
    ASSERT_TRUE(rig.bus->produce());
    ASSERT_TRUE(rig.bus->produce());
    Frame& f0 = get(*src);
    Frame& f1 = get(*src);
    EXPECT_EQ(FakeBus::number_in(f0.bayer.data()), expected++);
    EXPECT_EQ(FakeBus::number_in(f1.bayer.data()), expected++);
    const std::size_t queued = rig.bus->queued.size();
    src->enqueue(f1);  // the newer first: it must wait for the older
    EXPECT_EQ(rig.bus->queued.size(), queued);
    src->enqueue(f0);
    EXPECT_EQ(rig.bus->queued.size(), queued + 2);
  }
  EXPECT_EQ(rig.bus->mismatched, 0u);  // every frame held its own pixels
  EXPECT_EQ(src->usage_errors(), 0u);
}

TEST(IidcCapture, ReturnedBuffersWaitingBehindTheOldestGiveNoBuffer) {
  Rig rig;
  rig.options.skip_to_latest = false;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  Frame* f[4];
  for (auto& p : f) {
    ASSERT_TRUE(rig.bus->produce());
    p = &get(*src);
  }
  for (int i = 1; i < 4; ++i)
    src->enqueue(*f[i]);
  EXPECT_EQ(src->dequeue(10 * kMs).status, CaptureStatus::kNoBuffer);
  EXPECT_NE(src->last_error().find("1 lent, 3 returned"), std::string_view::npos);
  EXPECT_NE(src->last_error().find("oldest lent frame (sequence 0)"), std::string_view::npos)
      << src->last_error();
  src->enqueue(*f[0]);
  EXPECT_EQ(rig.bus->queued.size(), 4u);
}

TEST(IidcCapture, ForeignAndTwiceEnqueuedFramesAreCountedAndIgnored) {
  Rig rig;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  Frame stranger;
  src->enqueue(stranger);
  EXPECT_EQ(src->usage_errors(), 1u);
  EXPECT_NE(src->last_error().find("not from this source"), std::string_view::npos);
  ASSERT_TRUE(rig.bus->produce());
  Frame& f = get(*src);
  src->enqueue(f);
  src->enqueue(f);
  EXPECT_EQ(src->usage_errors(), 2u);
  EXPECT_NE(src->last_error().find("not lent out"), std::string_view::npos);
  EXPECT_EQ(rig.bus->queued.size(), 4u);  // the ring is intact
  ASSERT_TRUE(rig.bus->produce());
  EXPECT_EQ(FakeBus::number_in(get(*src).bayer.data()), 1u);
}

TEST(IidcCapture, BacklogIsSkippedToTheNewestAndCountedAsDropped) {
  Rig rig;
  rig.bus->report_frames_behind = true;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(rig.bus->produce());
    rig.bus->clock.t += 33 * kMs;
  }
  Frame& f = get(*src);
  EXPECT_EQ(FakeBus::number_in(f.bayer.data()), 2u);
  EXPECT_EQ(f.sequence, 2u);
  EXPECT_TRUE(f.flags & frame_flag::kAfterDrop);
  EXPECT_EQ(src->stats().dropped, 2u);
  EXPECT_EQ(src->stats().captured, 1u);
  EXPECT_EQ(rig.bus->queued.size(), 3u);  // the skipped ones went straight back
  src->enqueue(f);
  ASSERT_TRUE(rig.bus->produce());
  Frame& g = get(*src);
  EXPECT_EQ(g.sequence, 3u);
  EXPECT_EQ(g.flags, 0u);
  EXPECT_EQ(rig.bus->mismatched, 0u);
}

TEST(IidcCapture, WithoutSkippingTheBacklogIsDeliveredInOrder) {
  Rig rig;
  rig.options.skip_to_latest = false;
  rig.bus->report_frames_behind = true;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(rig.bus->produce());
    rig.bus->clock.t += 33 * kMs;
  }
  for (std::uint32_t i = 0; i < 3; ++i) {
    Frame& f = get(*src);
    EXPECT_EQ(FakeBus::number_in(f.bayer.data()), i);
    EXPECT_EQ(f.sequence, i);
    EXPECT_EQ(f.flags, 0u);
    src->enqueue(f);
  }
  EXPECT_EQ(src->stats().dropped, 0u);
}

TEST(IidcCapture, TimestampGapMeansLostFrames) {
  Rig rig;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  const std::uint64_t t0 = rig.bus->wall_us();
  const std::uint64_t period = 33333;  // 30 fps
  const std::uint64_t stamps[] = {t0, t0 + period, t0 + 4 * period + 900, t0 + 5 * period};
  const std::uint64_t want_seq[] = {0, 1, 4, 5};
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(rig.bus->produce(stamps[i]));
    Frame& f = get(*src);
    EXPECT_EQ(f.sequence, want_seq[i]) << i;
    EXPECT_EQ((f.flags & frame_flag::kAfterDrop) != 0, i == 2) << i;
    src->enqueue(f);
  }
  EXPECT_EQ(src->stats().dropped, 2u);
  // Jitter below 1.5 intervals is no loss.
  ASSERT_TRUE(rig.bus->produce(t0 + 6 * period + period / 3));
  Frame& f = get(*src);
  EXPECT_EQ(f.sequence, 6u);
  EXPECT_EQ(f.flags, 0u);
}

TEST(IidcCapture, CorruptFramesAreFlaggedAndCounted) {
  Rig rig;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  ASSERT_TRUE(rig.bus->produce(0, true));
  Frame& f = get(*src);
  EXPECT_TRUE(f.flags & frame_flag::kCorrupt);
  EXPECT_EQ(src->stats().corrupt, 1u);
  EXPECT_NE(src->last_error().find("dc1394_capture_is_frame_corrupt: frame 0"),
            std::string_view::npos)
      << src->last_error();
  src->enqueue(f);
  ASSERT_TRUE(rig.bus->produce());
  EXPECT_EQ(get(*src).flags, 0u);
  EXPECT_EQ(src->stats().corrupt, 1u);
}

TEST(IidcCapture, DeviceErrorsNameTheCall) {
  Rig rig;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  rig.bus->fail[static_cast<std::size_t>(Call::kDequeue)] = DC1394_FAILURE;
  EXPECT_EQ(src->dequeue(10 * kMs).status, CaptureStatus::kError);
  EXPECT_EQ(src->last_error(), "iidc: dc1394_capture_dequeue: Generic failure");
  rig.bus->fail[static_cast<std::size_t>(Call::kDequeue)] = DC1394_SUCCESS;
  rig.bus->wait_errno = EIO;
  EXPECT_EQ(src->dequeue(10 * kMs).status, CaptureStatus::kError);
  EXPECT_EQ(src->last_error(), "iidc: poll on dc1394_capture_get_fileno: Input/output error");
  rig.bus->wait_errno = 0;
  ASSERT_TRUE(rig.bus->produce());
  EXPECT_EQ(src->dequeue(10 * kMs).status, CaptureStatus::kOk);
}

TEST(IidcCapture, FailedEnqueueIsReportedByTheNextDequeue) {
  Rig rig;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  ASSERT_TRUE(rig.bus->produce());
  Frame& f = get(*src);
  rig.bus->fail[static_cast<std::size_t>(Call::kEnqueue)] = DC1394_IOCTL_FAILURE;
  src->enqueue(f);
  rig.bus->fail[static_cast<std::size_t>(Call::kEnqueue)] = DC1394_SUCCESS;
  EXPECT_EQ(src->dequeue(10 * kMs).status, CaptureStatus::kError);
  EXPECT_EQ(src->last_error(),
            "iidc: dc1394_capture_enqueue (ring position 0): IOCTL failure; 3 of 4 buffers left");
  // Capture goes on with the buffers that are left.
  ASSERT_TRUE(rig.bus->produce());
  EXPECT_EQ(src->dequeue(10 * kMs).status, CaptureStatus::kOk);
}

TEST(IidcCapture, FrameOfTheWrongSizeIsAnErrorAndItsBufferGoesBack) {
  Rig rig;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  rig.bus->frames[0].size[0] = 320;
  ASSERT_TRUE(rig.bus->produce());
  EXPECT_EQ(src->dequeue(10 * kMs).status, CaptureStatus::kError);
  EXPECT_NE(src->last_error().find("frame 0 is 320x480"), std::string_view::npos)
      << src->last_error();
  EXPECT_EQ(rig.bus->queued.size(), 4u);
  EXPECT_EQ(src->stats().dropped, 1u);
  ASSERT_TRUE(rig.bus->produce());
  Frame& f = get(*src);
  EXPECT_EQ(f.sequence, 1u);
  EXPECT_TRUE(f.flags & frame_flag::kAfterDrop);  // the bad frame is a gap
}

TEST(IidcCapture, CaptureTimeIsOnTheHalClockAndNeverLate) {
  Rig rig;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  // Transfer began 5 ms ago on the wall clock; the exposure ended before and lasted at most an
  // interval (33.333 ms at 30 fps, rounded to the microsecond).
  ASSERT_TRUE(rig.bus->produce(rig.bus->wall_us() - 5000));
  const std::uint64_t now = rig.bus->clock.t;
  Frame& f = get(*src);
  EXPECT_EQ(f.capture_ns, now - 5 * kMs - 33'333'000);
  src->enqueue(f);
  // A timestamp in the future (a wall-clock step): age 0, still one interval back.
  ASSERT_TRUE(rig.bus->produce(rig.bus->wall_us() + 700000));
  Frame& g = get(*src);
  EXPECT_EQ(g.capture_ns, rig.bus->clock.t - 33'333'000);
  src->enqueue(g);
}

TEST(IidcCapture, FrameWithoutTimestampIsAgedByTheWholeRing) {
  Rig rig;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  ASSERT_TRUE(rig.bus->produce());
  rig.bus->frames[static_cast<std::size_t>(rig.bus->current + 1)].timestamp = 0;
  Frame& f = get(*src);
  EXPECT_EQ(f.capture_ns, rig.bus->clock.t - 5 * 33'333'000ull);  // (ring 4 + 1) intervals
}

TEST(IidcCapture, DestructorStopsInTheRightOrder) {
  Rig rig;
  rig.options.skip_to_latest = false;
  {
    auto src = rig.open_typical();
    ASSERT_TRUE(src);
    ASSERT_TRUE(rig.bus->produce());
    ASSERT_TRUE(rig.bus->produce());
    get(*src);
    get(*src);  // two frames still lent at destruction
    rig.bus->log_frames = true;
    rig.bus->log.clear();
  }
  EXPECT_EQ(rig.bus->log,
            (std::vector<std::string>{"transmission off", "enqueue 0", "enqueue 1", "capture_stop",
                                      "close_camera", "dc1394_free"}));
}

}  // namespace
}  // namespace vigil::hal::test
