// Master facade against scripted drives on a lockstep fake bus: configuration
// sequence (exact SDO frames), boot deadline, heartbeat loss, SDO failures,
// CiA 402 enable/disable/quick stop incl. fault reset, EMCY, bad frames and
// the quick stop that follows any loss of trust.
#include "marca/hal/canopen/master.hpp"

#include <gtest/gtest.h>

#include <string>

#include "fake_bus.hpp"

using namespace canopen_test;
using co::EventKind;
using co::MasterPhase;
using co::Result;

namespace {

std::string str(const co::Reason& r) {
  return std::string(r.c_str());
}

// The drive answers on the next SYNC, so a command repeats for a cycle or two:
// compare the sequence of distinct commands.
std::vector<std::uint16_t> distinct(const std::vector<std::uint16_t>& cws) {
  std::vector<std::uint16_t> out;
  for (std::uint16_t c : cws) {
    if (out.empty() || out.back() != c) out.push_back(c);
  }
  return out;
}

std::array<std::uint8_t, 8> bytes(const CanFrame& f) {
  std::array<std::uint8_t, 8> b{};
  for (std::size_t i = 0; i < 8; ++i) b[i] = f.data[i];
  return b;
}

}  // namespace

TEST(CanopenMasterConfig, WheelchairDefaultIsValid) {
  co::Reason why;
  EXPECT_TRUE(co::validate(co::MasterConfig::wheelchair(), why)) << why.c_str();
  co::Master m(co::MasterConfig::wheelchair());
  EXPECT_TRUE(m.config_ok());
  EXPECT_EQ(m.node_count(), 5u);
  EXPECT_EQ(m.drive_count(), 2u);
  EXPECT_EQ(m.phase(), MasterPhase::kIdle);
}

TEST(CanopenMasterConfig, RejectsBadConfigurationsWithAReason) {
  co::Reason why;
  auto c = co::MasterConfig::wheelchair();
  c.nodes[1].id = 1;
  EXPECT_FALSE(co::validate(c, why));
  EXPECT_EQ(str(why), "nodes[1]: id 1 used twice");

  c = co::MasterConfig::wheelchair();
  c.nodes[2].id = 127;
  EXPECT_FALSE(co::validate(c, why));

  c = co::MasterConfig::wheelchair();
  c.drive.mode = 1;
  EXPECT_FALSE(co::validate(c, why));
  EXPECT_NE(str(why).find("drive.mode 1"), std::string::npos);

  c = co::MasterConfig::wheelchair();
  c.heartbeat_period_ms = 400;  // drives would time us out at 300 ms
  EXPECT_FALSE(co::validate(c, why));

  co::Master bad(c);
  EXPECT_FALSE(bad.config_ok());
  EXPECT_EQ(bad.configure(0), Result::kBadConfig);
  std::array<CanFrame, 4> buf{};
  co::FrameOutput out(buf);
  EXPECT_EQ(bad.tick(0, out).frames, 0u);
}

TEST(CanopenMasterConfig, SequenceListsEveryObject) {
  const co::ConfigSequence q = co::drive_config_sequence(co::DriveSettings{}, 1, 127);
  ASSERT_EQ(q.count, 27u);
  EXPECT_EQ(q.steps[0].index, 0x1017);
  EXPECT_EQ(q.steps[0].value, 100u);
  EXPECT_EQ(q.steps[1].index, 0x1016);
  EXPECT_EQ(q.steps[1].subindex, 1);
  EXPECT_EQ(q.steps[1].value, (127u << 16) | 300u);
  EXPECT_EQ(q.steps[2].value, 0x80000201u);  // RPDO1 disabled first
  EXPECT_EQ(q.steps[8].value, 0x201u);       // and enabled last
  EXPECT_EQ(q.steps[26].op, co::SdoOp::kUpload);
  EXPECT_EQ(q.steps[26].index, 0x6061);
}

TEST(CanopenMaster, HeartbeatAndSyncProducersKeepTheirPeriods) {
  Bus bus;
  ASSERT_EQ(bus.master.configure(bus.now_ns), Result::kOk);
  bus.run_ms(1000);
  int sync = 0;
  std::vector<std::uint8_t> hb;
  for (const CanFrame& f : bus.sent) {
    if (f.id == 0x080) ++sync;
    if (f.id == 0x77F) hb.push_back(f.data[0]);
  }
  EXPECT_EQ(sync, 100);  // 10 ms period over 1 s of 10 ms ticks
  EXPECT_EQ(bus.master.counters().sync_overruns, 0u);
  ASSERT_EQ(hb.size(), 10u);  // 100 ms period: 10, 110, ..., 910 ms
  EXPECT_EQ(hb[0], 0x00);     // boot-up first
  EXPECT_EQ(hb[1], 0x7F);     // then pre-operational until started
  EXPECT_EQ(bus.sent.front().id, 0x77Fu);
  // The reset-communication broadcast goes out with the first tick.
  bool reset = false;
  for (const CanFrame& f : bus.sent)
    reset = reset || (f.id == 0 && f.data[0] == 0x82 && f.data[1] == 0);
  EXPECT_TRUE(reset);
}

TEST(CanopenMaster, ConfiguresDrivesWithTheExactSdoSequence) {
  Bus bus;
  ASSERT_TRUE(bus.configure());
  ASSERT_EQ(bus.master.phase(), MasterPhase::kConfigured) << bus.master.reason().c_str();
  EXPECT_TRUE(bus.has_event(EventKind::kConfigured));
  EXPECT_TRUE(bus.master.drive(0).configured);
  EXPECT_TRUE(bus.master.drive(1).configured);

  const auto& req = bus.drive1.sdo_requests;
  ASSERT_EQ(req.size(), 27u);
  using B = std::array<std::uint8_t, 8>;
  EXPECT_EQ(bytes(req[0]), (B{0x2B, 0x17, 0x10, 0x00, 0x64, 0x00, 0x00, 0x00}));
  EXPECT_EQ(bytes(req[1]), (B{0x23, 0x16, 0x10, 0x01, 0x2C, 0x01, 0x7F, 0x00}));
  EXPECT_EQ(bytes(req[2]), (B{0x23, 0x00, 0x14, 0x01, 0x01, 0x02, 0x00, 0x80}));
  EXPECT_EQ(bytes(req[3]), (B{0x2F, 0x00, 0x16, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(bytes(req[4]), (B{0x23, 0x00, 0x16, 0x01, 0x10, 0x00, 0x40, 0x60}));
  EXPECT_EQ(bytes(req[5]), (B{0x23, 0x00, 0x16, 0x02, 0x20, 0x00, 0xFF, 0x60}));
  EXPECT_EQ(bytes(req[6]), (B{0x2F, 0x00, 0x16, 0x00, 0x02, 0x00, 0x00, 0x00}));
  EXPECT_EQ(bytes(req[7]), (B{0x2F, 0x00, 0x14, 0x02, 0x01, 0x00, 0x00, 0x00}));
  EXPECT_EQ(bytes(req[8]), (B{0x23, 0x00, 0x14, 0x01, 0x01, 0x02, 0x00, 0x00}));
  EXPECT_EQ(bytes(req[11]), (B{0x23, 0x00, 0x1A, 0x01, 0x10, 0x00, 0x41, 0x60}));
  EXPECT_EQ(bytes(req[12]), (B{0x23, 0x00, 0x1A, 0x02, 0x20, 0x00, 0x6C, 0x60}));
  EXPECT_EQ(bytes(req[18]), (B{0x23, 0x01, 0x1A, 0x01, 0x20, 0x00, 0x64, 0x60}));
  EXPECT_EQ(bytes(req[24]), (B{0x2F, 0x60, 0x60, 0x00, 0x03, 0x00, 0x00, 0x00}));
  EXPECT_EQ(bytes(req[25]), (B{0x2B, 0x5A, 0x60, 0x00, 0x02, 0x00, 0x00, 0x00}));
  EXPECT_EQ(bytes(req[26]), (B{0x40, 0x61, 0x60, 0x00, 0x00, 0x00, 0x00, 0x00}));
  // Every step equals the documented sequence, for both drives.
  for (co::NodeId node : {co::NodeId{1}, co::NodeId{2}}) {
    const auto& r = node == 1 ? bus.drive1.sdo_requests : bus.drive2.sdo_requests;
    const co::ConfigSequence q = co::drive_config_sequence(co::DriveSettings{}, node, 127);
    ASSERT_EQ(r.size(), q.count);
    for (std::size_t i = 0; i < q.count; ++i) {
      co::sdo::Message m{};
      ASSERT_EQ(co::sdo::decode_request(r[i], m), co::FrameError::kNone);
      EXPECT_EQ(m.index, q.steps[i].index) << i;
      EXPECT_EQ(m.subindex, q.steps[i].subindex) << i;
      if (q.steps[i].op == co::SdoOp::kDownload) {
        EXPECT_EQ(m.len, q.steps[i].size) << i;
        EXPECT_EQ(co::get_u32(m.data.data()) &
                      (q.steps[i].size == 4 ? 0xFFFFFFFFu : (1u << (8 * q.steps[i].size)) - 1),
                  q.steps[i].value)
            << i;
      }
    }
  }
  // The fake drive holds the result (and would have aborted a mapping write on an enabled PDO).
  EXPECT_EQ(bus.drive2.od[key(0x1016, 1)], (std::vector<std::uint8_t>{0x2C, 0x01, 0x7F, 0x00}));
  EXPECT_EQ(bus.drive2.od[key(0x1800, 1)], (std::vector<std::uint8_t>{0x82, 0x01, 0x00, 0x00}));
}

TEST(CanopenMaster, NodeThatNeverBootsFailsConfigurationAfterItsDeadline) {
  Bus bus;
  bus.laser.mute = true;
  ASSERT_EQ(bus.master.configure(bus.now_ns), Result::kOk);
  bus.run_ms(2000);
  EXPECT_EQ(bus.master.phase(), MasterPhase::kConfiguring);  // not one tick early
  bus.run_ms(20);
  ASSERT_EQ(bus.master.phase(), MasterPhase::kFailed);
  EXPECT_EQ(str(bus.master.reason()), "node 3 (laser) did not boot within 2000 ms");
  EXPECT_TRUE(bus.master.node(2).fault);
  EXPECT_FALSE(bus.master.node(2).seen);
  EXPECT_TRUE(bus.has_event(EventKind::kBootTimeout));
  EXPECT_EQ(bus.master.start(bus.now_ns), Result::kWrongPhase);
}

// A silent drive is configured again from its first step (kConfigAttempts in
// all) before the bring-up fails with the last attempt's reason.
TEST(CanopenMaster, SdoTimeoutDuringConfigurationAbortsAndFails) {
  Bus bus;
  bus.drive2.answer_sdo = false;
  ASSERT_TRUE(bus.configure());
  ASSERT_EQ(bus.master.phase(), MasterPhase::kFailed);
  EXPECT_EQ(str(bus.master.reason()),
            "node 2 (right drive) configuration failed at 0x1017:00: no SDO response within "
            "200 ms (sent abort 0x05040000)");
  // The abort 0x05040000 went out on 0x602.
  bool abort_sent = false;
  for (const CanFrame& f : bus.sent) {
    abort_sent = abort_sent ||
                 (f.id == 0x602 && bytes(f) == std::array<std::uint8_t, 8>{0x80, 0x17, 0x10, 0x00,
                                                                           0x00, 0x00, 0x04, 0x05});
  }
  EXPECT_TRUE(abort_sent);
  EXPECT_EQ(bus.master.counters().sdo_failures, 3u);
  EXPECT_EQ(bus.master.counters().config_retries, 2u);
}

TEST(CanopenMaster, SdoAbortNamesNodeObjectAndAbortText) {
  Bus bus;
  bus.drive1.abort_on_write[key(0x1600, 1)] = co::sdo_abort::kNotMappable;
  ASSERT_TRUE(bus.configure());
  ASSERT_EQ(bus.master.phase(), MasterPhase::kFailed);
  EXPECT_EQ(str(bus.master.reason()),
            "node 1 (left drive) configuration failed at 0x1600:01: SDO abort 0x06040041 "
            "(object cannot be mapped to the PDO)");
  EXPECT_TRUE(bus.master.node(0).fault);
}

TEST(CanopenMaster, ModeReadBackMismatchFailsConfiguration) {
  Bus bus;
  bus.drive1.mode_display_override = 1;
  ASSERT_TRUE(bus.configure());
  ASSERT_EQ(bus.master.phase(), MasterPhase::kFailed);
  EXPECT_EQ(str(bus.master.reason()),
            "node 1 (left drive) configuration failed: 0x6061:00 reads 1 (Profile position), "
            "expected 3 (Profile velocity)");
}

TEST(CanopenMaster, CyclicSyncVelocityModeIsWrittenAndVerified) {
  auto cfg = co::MasterConfig::wheelchair();
  cfg.drive.mode = 9;
  Bus bus(cfg);
  ASSERT_TRUE(bus.configure());
  EXPECT_EQ(bus.master.phase(), MasterPhase::kConfigured) << bus.master.reason().c_str();
  EXPECT_EQ(bus.drive1.od[key(0x6060, 0)], (std::vector<std::uint8_t>{9}));
}

TEST(CanopenMaster, StartSendsNmtStartAndDrivesReportStatus) {
  Bus bus;
  ASSERT_TRUE(bus.start());
  bool start_sent = false;
  for (const CanFrame& f : bus.sent) start_sent = start_sent || (f.id == 0 && f.data[0] == 0x01);
  EXPECT_TRUE(start_sent);
  EXPECT_EQ(bus.drive1.nmt(), co::NmtState::kOperational);
  const co::DriveView d = bus.master.drive(0);
  EXPECT_TRUE(d.alive);
  EXPECT_EQ(d.state, PowerState::kReadyToSwitchOn);  // idle goal is "disabled"
  EXPECT_EQ(d.target_units, 0);
  EXPECT_TRUE(bus.master.trust_drives());
  // Our heartbeat now says operational.
  EXPECT_EQ(bus.sent.back().id == 0x77F ? bus.sent.back().data[0] : 0x05, 0x05);
}

TEST(CanopenMaster, EnableSequenceThenVelocityOnlyWhenOperationEnabled) {
  Bus bus;
  ASSERT_TRUE(bus.start());
  ASSERT_EQ(bus.master.set_velocity(0, 1.5), Result::kOk);
  ASSERT_EQ(bus.master.set_velocity(1, -2.0), Result::kOk);
  bus.run_ms(30);
  EXPECT_EQ(bus.drive1.last_target, 0);  // not enabled yet: zero on the wire
  const std::size_t mark = bus.sent.size();
  ASSERT_EQ(bus.master.enable_drives(bus.now_ns), Result::kOk);
  ASSERT_TRUE(bus.run_until([&] {
    return bus.master.drive(0).state == PowerState::kOperationEnabled &&
           bus.master.drive(1).state == PowerState::kOperationEnabled;
  }));
  bus.run_ms(30);
  const auto cws = distinct(bus.controlwords_to(1, mark));
  // From Ready to switch on: Switch on, then Enable operation.
  ASSERT_GE(cws.size(), 2u);
  EXPECT_EQ(cws[0], 0x0007);
  EXPECT_EQ(cws.back(), 0x000F);
  EXPECT_EQ(bus.drive1.last_target, 1500);
  EXPECT_EQ(bus.drive2.last_target, -2000);
  EXPECT_DOUBLE_EQ(bus.master.drive(0).velocity_rad_s, 1.5);
  EXPECT_DOUBLE_EQ(bus.master.drive(1).velocity_rad_s, -2.0);
  EXPECT_EQ(bus.master.drive(0).progress, co::DriveProgress::kReached);
}

TEST(CanopenMaster, EnableFromSwitchOnDisabledUsesShutdownFirst) {
  Bus bus;
  ASSERT_TRUE(bus.start());
  ASSERT_EQ(bus.master.disable_drives(bus.now_ns), Result::kOk);
  bus.drive1.state = PowerState::kSwitchOnDisabled;
  bus.drive1.ignore_controlword = true;
  bus.run_ms(30);
  bus.drive1.ignore_controlword = false;
  const std::size_t mark = bus.sent.size();
  ASSERT_EQ(bus.master.enable_drives(bus.now_ns), Result::kOk);
  ASSERT_TRUE(
      bus.run_until([&] { return bus.master.drive(0).state == PowerState::kOperationEnabled; }));
  const auto cws = distinct(bus.controlwords_to(1, mark));
  ASSERT_GE(cws.size(), 3u);
  EXPECT_EQ(cws[0], 0x0006);
  EXPECT_EQ(cws[1], 0x0007);
  EXPECT_EQ(cws[2], 0x000F);
}

TEST(CanopenMaster, FaultIsResetBeforeEnabling) {
  Bus bus;
  ASSERT_TRUE(bus.start());
  bus.drive2.inject_fault();
  bus.run_ms(30);
  EXPECT_EQ(bus.master.drive(1).state, PowerState::kFault);
  EXPECT_TRUE(bus.master.drive(1).fault);
  const std::size_t mark = bus.sent.size();
  ASSERT_EQ(bus.master.enable_drives(bus.now_ns), Result::kOk);
  ASSERT_TRUE(
      bus.run_until([&] { return bus.master.drive(1).state == PowerState::kOperationEnabled; }));
  const auto cws = distinct(bus.controlwords_to(2, mark));
  ASSERT_GE(cws.size(), 5u);
  EXPECT_EQ(cws[0], 0x0000);  // low half of the reset edge
  EXPECT_EQ(cws[1], 0x0080);  // rising edge: fault reset
  EXPECT_EQ(cws[2], 0x0006);
  EXPECT_EQ(cws[3], 0x0007);
  EXPECT_EQ(cws[4], 0x000F);
  EXPECT_TRUE(bus.master.trust_drives());
}

TEST(CanopenMaster, FaultResetThatDoesNotWorkFailsWithReason) {
  Bus bus;
  ASSERT_TRUE(bus.start());
  bus.drive1.fault_reset_works = false;
  bus.drive1.inject_fault();
  bus.run_ms(30);
  ASSERT_EQ(bus.master.enable_drives(bus.now_ns), Result::kOk);
  bus.run_ms(600);
  // The failure is latched in the view; the goal is now quick stop for every drive.
  EXPECT_EQ(bus.master.drive(0).goal, co::DriveGoal::kQuickStop);
  EXPECT_EQ(str(*bus.master.drive(0).failure),
            "drive 1 (left drive) fault reset failed: still Fault, statusword 0x0218");
  EXPECT_FALSE(bus.master.trust_drives());
  EXPECT_EQ(bus.drive2.controlwords.back(), 0x0002);  // the other drive is quick-stopped
}

TEST(CanopenMaster, EnableTimeoutNamesTheStuckState) {
  Bus bus;
  ASSERT_TRUE(bus.start());
  bus.drive2.state = PowerState::kSwitchOnDisabled;
  bus.drive2.extra_status_bits = 0x0210;
  bus.drive2.ignore_controlword = true;
  bus.run_ms(20);
  ASSERT_EQ(bus.master.enable_drives(bus.now_ns), Result::kOk);
  bus.run_ms(500);
  EXPECT_EQ(bus.master.drive(1).progress, co::DriveProgress::kInProgress);
  EXPECT_TRUE(bus.master.trust_drives());
  bus.run_ms(20);
  ASSERT_FALSE(bus.master.drive(1).failure->empty());
  EXPECT_EQ(bus.master.drive(1).goal, co::DriveGoal::kQuickStop);
  EXPECT_EQ(str(*bus.master.drive(1).failure),
            "drive 2 (right drive) stuck in Switch on disabled: statusword 0x0250 (enable)");
  EXPECT_FALSE(bus.master.trust_drives());
  EXPECT_NE(str(bus.master.trust_reason()).find("stuck in Switch on disabled"), std::string::npos);
  EXPECT_TRUE(bus.has_event(EventKind::kDriveFailed));
  EXPECT_TRUE(bus.has_event(EventKind::kTrustLost));
  EXPECT_EQ(bus.drive1.controlwords.back(), 0x0002);
  EXPECT_EQ(bus.drive1.last_target, 0);
}

TEST(CanopenMaster, DisableStepsDownThroughSwitchedOn) {
  Bus bus;
  ASSERT_TRUE(bus.enable());
  ASSERT_EQ(bus.master.set_velocity(0, 1.0), Result::kOk);
  bus.run_ms(30);
  const std::size_t mark = bus.sent.size();
  ASSERT_EQ(bus.master.disable_drives(bus.now_ns), Result::kOk);
  ASSERT_TRUE(
      bus.run_until([&] { return bus.master.drive(0).state == PowerState::kReadyToSwitchOn; }));
  const auto cws = distinct(bus.controlwords_to(1, mark));
  ASSERT_GE(cws.size(), 2u);
  EXPECT_EQ(cws[0], 0x0007);  // disable operation (controlled stop)
  EXPECT_EQ(cws[1], 0x0006);  // shutdown
  EXPECT_EQ(bus.drive1.last_target, 0);
  EXPECT_EQ(bus.master.drive(0).progress, co::DriveProgress::kReached);
  EXPECT_TRUE(bus.master.trust_drives());
}

TEST(CanopenMaster, QuickStopAllCommandsQuickStopAndZeroVelocity) {
  Bus bus;
  ASSERT_TRUE(bus.enable());
  ASSERT_EQ(bus.master.set_velocity(0, 3.0), Result::kOk);
  bus.run_ms(30);
  EXPECT_EQ(bus.drive1.last_target, 3000);
  bus.master.quick_stop_all(bus.now_ns);
  bus.run_ms(30);
  EXPECT_EQ(bus.drive1.controlwords.back(), 0x0002);
  EXPECT_EQ(bus.drive2.controlwords.back(), 0x0002);
  EXPECT_EQ(bus.drive1.last_target, 0);
  EXPECT_EQ(bus.master.drive(0).progress, co::DriveProgress::kReached);
  EXPECT_NE(bus.master.drive(0).state, PowerState::kOperationEnabled);
}

TEST(CanopenMaster, HeartbeatLossQuickStopsAllDrivesWithReason) {
  Bus bus;
  ASSERT_TRUE(bus.enable());
  ASSERT_EQ(bus.master.set_velocity(1, 2.0), Result::kOk);
  bus.run_ms(25);
  bus.drive1.mute = true;  // heartbeat and PDOs gone
  bus.run_ms(400);
  EXPECT_FALSE(bus.master.trust_drives());
  EXPECT_FALSE(bus.master.node(0).alive);
  EXPECT_TRUE(bus.master.node(0).fault);
  // TPDO staleness (100 ms) trips first; the heartbeat loss is reported on the node.
  EXPECT_EQ(str(bus.master.trust_reason()).rfind("node 1 (left drive) TPDO1 stale", 0), 0u)
      << bus.master.trust_reason().c_str();
  const std::string hb = str(*bus.master.node(0).fault_reason);
  EXPECT_EQ(hb.rfind("node 1 (left drive) heartbeat lost: none for 3", 0), 0u) << hb;
  EXPECT_NE(hb.find("ms, limit 300 ms"), std::string::npos) << hb;
  EXPECT_EQ(bus.drive2.controlwords.back(), 0x0002);
  EXPECT_EQ(bus.drive2.last_target, 0);
  // Enabling again is refused until trust is acknowledged, and that needs the drive back.
  EXPECT_EQ(bus.master.enable_drives(bus.now_ns), Result::kNoTrust);
  EXPECT_EQ(bus.master.acknowledge_trust_loss(bus.now_ns), Result::kNoTrust);
  bus.drive1.mute = false;
  bus.run_ms(200);
  EXPECT_TRUE(bus.has_event(EventKind::kHeartbeatResumed));
  EXPECT_EQ(bus.master.acknowledge_trust_loss(bus.now_ns), Result::kOk);
  EXPECT_EQ(bus.master.enable_drives(bus.now_ns), Result::kOk);
}

TEST(CanopenMaster, HeartbeatLossOfADeviceIsReportedExactly) {
  auto cfg = co::MasterConfig::wheelchair();
  Bus bus(cfg);
  ASSERT_TRUE(bus.start());
  bus.joystick.mute = true;
  bus.run_ms(500);
  const co::NodeView j = bus.master.node(4);
  EXPECT_FALSE(j.alive);
  ASSERT_TRUE(j.fault);
  // Last heartbeat at a multiple of 10 ms; detection at the first tick past 300 ms.
  EXPECT_EQ(str(*j.fault_reason),
            "node 5 (joystick) heartbeat lost: none for 310 ms, limit 300 ms");
  EXPECT_TRUE(bus.master.trust_drives());  // a device is not a drive
}

TEST(CanopenMaster, StaleTpdoLosesTrust) {
  Bus bus;
  ASSERT_TRUE(bus.enable());
  bus.drive2.send_tpdo1 = false;
  bus.run_ms(150);
  EXPECT_FALSE(bus.master.trust_drives());
  EXPECT_EQ(str(bus.master.trust_reason()),
            "node 2 (right drive) TPDO1 stale: none for 110 ms, limit 100 ms");
  EXPECT_FALSE(bus.master.drive(1).alive);
  EXPECT_TRUE(bus.master.drive(0).alive);
  EXPECT_EQ(bus.drive1.controlwords.back(), 0x0002);
}

TEST(CanopenMaster, UnexpectedNmtStateOfADriveLosesTrust) {
  Bus bus;
  ASSERT_TRUE(bus.enable());
  bus.drive1.set_nmt(co::NmtState::kPreOperational);
  bus.run_ms(500);
  EXPECT_FALSE(bus.master.trust_drives());
  EXPECT_EQ(str(*bus.master.node(0).fault_reason),
            "node 1 (left drive) unexpected NMT state Pre-operational (expected Operational)");
  EXPECT_TRUE(bus.has_event(EventKind::kUnexpectedState));
}

TEST(CanopenMaster, DriveRebootWhileRunningLosesTrust) {
  Bus bus;
  ASSERT_TRUE(bus.enable());
  std::vector<CanFrame> ignored;
  bus.master.on_frame(co::encode_heartbeat(2, co::NmtState::kBootUp), bus.now_ns);
  EXPECT_FALSE(bus.master.trust_drives());
  EXPECT_EQ(str(bus.master.trust_reason()),
            "node 2 (right drive) rebooted: boot-up received while running");
  EXPECT_FALSE(bus.master.drive(1).configured);
}

TEST(CanopenMaster, BusOffLosesTrustUntilFramesFlowAgain) {
  Bus bus;
  ASSERT_TRUE(bus.enable());
  CanFrame err{};
  err.flags = CanFrame::kError;
  err.id = 0x40;  // CAN_ERR_BUSOFF
  err.len = 8;
  bus.master.on_frame(err, bus.now_ns);
  EXPECT_FALSE(bus.master.trust_drives());
  EXPECT_EQ(str(bus.master.trust_reason()),
            "CAN bus-off: the controller left the bus, drive state unknown");
  EXPECT_EQ(bus.master.counters().bus_off, 1u);
  EXPECT_EQ(bus.master.acknowledge_trust_loss(bus.now_ns), Result::kNoTrust);
  bus.run_ms(150);
  EXPECT_EQ(bus.drive1.controlwords.back(), 0x0002);
  EXPECT_EQ(bus.master.acknowledge_trust_loss(bus.now_ns), Result::kOk);
}

TEST(CanopenMaster, EmcyIsDecodedKeptAndResetByCodeZero) {
  Bus bus;
  ASSERT_TRUE(bus.start());
  co::Emcy e{};
  e.code = 0x2310;
  e.error_register = 0x03;
  e.manufacturer = {0x01, 0x02, 0x03, 0x04, 0x05};
  bus.master.on_frame(co::encode_emcy(1, e), bus.now_ns);
  co::NodeView n = bus.master.node(0);
  EXPECT_EQ(n.emcy_count, 1u);
  EXPECT_TRUE(n.emcy_active);
  EXPECT_EQ(std::string(n.last_emcy->c_str()),
            "0x2310 current: current, device output side; register 0x03 [generic current]; "
            "manufacturer 01 02 03 04 05");
  EXPECT_EQ(std::string(bus.master.drive(0).last_emcy->c_str()), std::string(n.last_emcy->c_str()));
  bus.master.on_frame(co::encode_emcy(1, co::Emcy{}), bus.now_ns);
  n = bus.master.node(0);
  EXPECT_EQ(n.emcy_count, 2u);
  EXPECT_FALSE(n.emcy_active);
  EXPECT_EQ(bus.master.counters().emcy_rx, 2u);
  bus.step();
  EXPECT_TRUE(bus.has_event(EventKind::kEmcy));
}

TEST(CanopenMaster, BadFramesAreCountedWithReasonAndChangeNothing) {
  Bus bus;
  ASSERT_TRUE(bus.enable());
  ASSERT_EQ(bus.master.set_velocity(0, 1.0), Result::kOk);
  bus.run_ms(30);
  const co::DriveView before = bus.master.drive(0);
  const co::MasterCounters c0 = bus.master.counters();

  CanFrame shortp = co::drive_pdo::encode_tpdo1(1, {0x0218, 99999});
  shortp.len = 5;
  bus.master.on_frame(shortp, bus.now_ns);
  EXPECT_EQ(bus.master.counters().rejected_length, c0.rejected_length + 1);
  EXPECT_EQ(
      str(bus.master.last_reject()),
      "node 1 (left drive) frame 0x181 len 5: TPDO1 (statusword, velocity): wrong data length");

  bus.master.on_frame(co::drive_pdo::encode_tpdo1(1, {0x0237, 900000}), bus.now_ns);
  EXPECT_EQ(bus.master.counters().rejected_value, c0.rejected_value + 1);
  EXPECT_NE(str(bus.master.last_reject()).find("900.000 rad/s, limit 40.0"), std::string::npos)
      << bus.master.last_reject().c_str();

  bus.master.on_frame(co::drive_pdo::encode_tpdo1(1, {0x0001, 0}), bus.now_ns);
  EXPECT_EQ(bus.master.counters().rejected_value, c0.rejected_value + 2);
  EXPECT_NE(str(bus.master.last_reject()).find("(0x0001)"), std::string::npos);

  bus.master.on_frame(co::encode_heartbeat(9, co::NmtState::kOperational), bus.now_ns);
  EXPECT_EQ(bus.master.counters().rejected_unexpected_node, c0.rejected_unexpected_node + 1);
  EXPECT_EQ(str(bus.master.last_reject()),
            "frame 0x709 (heartbeat) from node 9, which is not on the configured bus");

  bus.master.on_frame(co::make_frame(0x7E5, 8), bus.now_ns);
  EXPECT_EQ(bus.master.counters().rejected_unknown_id, c0.rejected_unknown_id + 1);

  CanFrame ext = co::drive_pdo::encode_tpdo1(1, {0x0218, 0});
  ext.flags = CanFrame::kExtended;
  bus.master.on_frame(ext, bus.now_ns);
  EXPECT_EQ(bus.master.counters().rejected_format, c0.rejected_format + 1);

  CanFrame badhb = co::encode_heartbeat(1, co::NmtState::kOperational);
  badhb.data[0] = 0x33;
  bus.master.on_frame(badhb, bus.now_ns);
  CanFrame shortemcy = co::encode_emcy(2, co::Emcy{0x1000, 1, {}});
  shortemcy.len = 4;
  bus.master.on_frame(shortemcy, bus.now_ns);
  EXPECT_EQ(bus.master.node(1).emcy_count, 0u);

  bus.master.on_frame(co::encode_nmt(co::NmtCommand::kStop, 0), bus.now_ns);
  EXPECT_EQ(bus.master.counters().rejected_unexpected, c0.rejected_unexpected + 1);

  const co::DriveView after = bus.master.drive(0);
  EXPECT_EQ(after.statusword, before.statusword);
  EXPECT_EQ(after.state, before.state);
  EXPECT_DOUBLE_EQ(after.velocity_rad_s, before.velocity_rad_s);
  EXPECT_TRUE(bus.master.trust_drives());  // 3 bad PDOs in a row: below the limit of 5
  EXPECT_EQ(bus.master.node(0).nmt_state, 0x05);
}

TEST(CanopenMaster, RepeatedBadPdosLoseTrust) {
  Bus bus;
  ASSERT_TRUE(bus.enable());
  bus.tamper = [](std::vector<CanFrame>& frames) {
    for (CanFrame& f : frames) {
      if (f.id == 0x182) f.len = 7;
    }
  };
  bus.run_ms(60);
  EXPECT_FALSE(bus.master.trust_drives());
  EXPECT_EQ(
      str(bus.master.trust_reason()).rfind("node 2 (right drive): 5 bad PDOs in a row, last: ", 0),
      0u)
      << bus.master.trust_reason().c_str();
  EXPECT_EQ(bus.drive1.controlwords.back(), 0x0002);
}

TEST(CanopenMaster, VelocityCommandsOutOfRangeAreRefused) {
  Bus bus;
  ASSERT_TRUE(bus.enable());
  ASSERT_EQ(bus.master.set_velocity(0, 2.0), Result::kOk);
  EXPECT_EQ(bus.master.set_velocity(0, 25.0), Result::kOutOfRange);
  EXPECT_EQ(bus.master.set_velocity(0, std::nan("")), Result::kOutOfRange);
  EXPECT_EQ(bus.master.set_velocity(2, 1.0), Result::kUnknownDrive);
  bus.run_ms(30);
  EXPECT_EQ(bus.drive1.last_target, 2000);  // the last valid command stays in force
}

TEST(CanopenMaster, FullOutputIsCountedAndSdoRetried) {
  Bus bus;
  ASSERT_EQ(bus.master.configure(bus.now_ns), Result::kOk);
  // Ticks with room for a single frame: the configuration still completes.
  std::int64_t now = 0;
  std::uint32_t refused = 0;
  for (int i = 0; i < 2000 && bus.master.phase() == MasterPhase::kConfiguring; ++i) {
    now += 5 * kMs;
    std::array<CanFrame, 1> one{};
    co::FrameOutput out(one);
    refused += bus.master.tick(now, out).refused;
    std::vector<CanFrame> replies;
    for (const CanFrame& f : out.frames()) {
      for (FakeNode* n : bus.nodes()) n->on_frame(f, now, replies);
    }
    for (FakeNode* n : bus.nodes()) n->on_time(now, replies);
    for (const CanFrame& f : replies) bus.master.on_frame(f, now);
  }
  EXPECT_GT(refused, 0u);
  EXPECT_EQ(bus.master.counters().output_full, refused);
  EXPECT_EQ(bus.master.phase(), MasterPhase::kConfigured) << bus.master.reason().c_str();
}

TEST(CanopenMaster, NmtCommandsToOneNode) {
  Bus bus;
  ASSERT_TRUE(bus.start());
  ASSERT_EQ(bus.master.send_nmt(co::NmtCommand::kStop, 3), Result::kOk);
  bus.step();
  EXPECT_EQ(bus.laser.nmt(), co::NmtState::kStopped);
  EXPECT_EQ(bus.bms.nmt(), co::NmtState::kOperational);
  EXPECT_EQ(bus.master.send_nmt(co::NmtCommand::kStart, 200), Result::kOutOfRange);
  // The commanded state is the expected one: no fault for the stopped laser.
  bus.run_ms(1000);
  EXPECT_FALSE(bus.master.node(2).fault) << bus.master.node(2).fault_reason->c_str();
  EXPECT_EQ(bus.master.node(2).nmt_state, 0x04);
  // A commanded reset of a device is a boot, not a fault.
  ASSERT_EQ(bus.master.send_nmt(co::NmtCommand::kResetNode, 4), Result::kOk);
  bus.run_ms(50);
  EXPECT_FALSE(bus.master.node(3).fault);
  EXPECT_EQ(bus.master.node(3).boot_count, 2u);
  EXPECT_TRUE(bus.master.trust_drives());
}

TEST(CanopenMaster, CommandedResetOfADriveStillLosesTrust) {
  Bus bus;
  ASSERT_TRUE(bus.enable());
  ASSERT_EQ(bus.master.send_nmt(co::NmtCommand::kResetCommunication, 1), Result::kOk);
  bus.run_ms(30);
  EXPECT_FALSE(bus.master.trust_drives());
  EXPECT_EQ(str(bus.master.trust_reason()),
            "node 1 (left drive) reset on request: its configuration is gone");
  EXPECT_FALSE(bus.master.drive(0).configured);
}

TEST(CanopenMaster, SyncOncePerTickDespiteJitterAndOverrunsCounted) {
  Bus bus;
  ASSERT_EQ(bus.master.configure(bus.now_ns), Result::kOk);
  std::array<CanFrame, co::kMaxFramesPerTick> buf{};
  std::int64_t now = 0;
  int syncs = 0;
  for (int i = 0; i < 200; ++i) {
    now += (i % 2 == 0) ? 9'900'000 : 10'100'000;  // +-100 us around the 10 ms period
    co::FrameOutput out(buf);
    (void)bus.master.tick(now, out);
    for (const CanFrame& f : out.frames()) syncs += f.id == 0x080 ? 1 : 0;
  }
  EXPECT_EQ(syncs, 200);
  EXPECT_EQ(bus.master.counters().sync_overruns, 0u);
  now += 30 * kMs;  // the loop stalled for two cycles
  co::FrameOutput out(buf);
  (void)bus.master.tick(now, out);
  EXPECT_EQ(bus.master.counters().sync_overruns, 1u);
  now += 10 * kMs;
  co::FrameOutput out2(buf);
  (void)bus.master.tick(now, out2);
  bool sync = false;
  for (const CanFrame& f : out2.frames()) sync = sync || f.id == 0x080;
  EXPECT_TRUE(sync);
}
