// Allocation test: the whole loop (executive, tasks exchanging AclMessages
// through rings, TermWriter content, X-timestamps, timing, supervision, fake
// watchdog) is built before start(); thousands of cycles then run with ZERO
// heap allocations and frees. Global operator new/delete (every variant) and
// the malloc family are replaced in this executable only, with counters.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"  // replaces operator new/delete and malloc in this binary

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>

#include "marca/acl/agent_directory.hpp"
#include "marca/acl/message.hpp"
#include "marca/acl/term.hpp"
#include "marca/rt/executive.hpp"
#include "marca/rt/report.hpp"
#include "marca/rt/ring.hpp"

// The agent set `marca demo` and `marca rt-latency` run, over the real AclBus.
#include "demo_agents.hpp"

namespace {

using marca::acl::AclMessage;
using marca::acl::AgentId;
using marca::acl::Performative;
using marca::acl::TermStatus;
using marca::acl::TermWriter;
using namespace marca::rt;

using alloc_count::Counts;
using alloc_count::snapshot;

using Inbox = Ring<AclMessage, 16>;

// Three agents in the shape of the demo: sensor informs sentry of a range;
// sentry requests nav to slow down when it is short; nav agrees.
struct Sensor {
  AgentId self{}, sentry{};
  Inbox* to_sentry{nullptr};
  AclMessage msg{};
  std::uint64_t sent{0}, refused{0}, build_errors{0};
  void step(TaskContext& tc) noexcept {
    msg.clear();
    msg.performative = Performative::kInform;
    msg.sender = self;
    (void)msg.receivers.add(sentry);
    TermWriter w{msg.content};
    (void)w.open();
    (void)w.symbol("range");
    (void)w.integer(static_cast<std::int64_t>(200 + (tc.cycle() * 37) % 1800));  // mm
    (void)w.close();
    const bool ok = w.finish() == TermStatus::kOk && marca::acl::set_timestamp(msg, tc.now_ns() / 1'000'000);
    if (!ok) ++build_errors;
    if (to_sentry->try_push(msg)) {
      ++sent;
    } else {
      ++refused;
    }
    tc.alive();
  }
};

struct Sentry {
  AgentId self{}, nav{};
  Inbox* inbox{nullptr};
  Inbox* replies{nullptr};
  Inbox* to_nav{nullptr};
  AclMessage in{}, out{};
  std::uint64_t informs{0}, requests{0}, agrees{0}, refused{0};
  void step(TaskContext& tc) noexcept {
    for (int i = 0; i < 4 && inbox->try_pop(in); ++i) {
      ++informs;
      const auto range = in.content.root().child(1);
      if (range.valid() && range.integer() < 500) {
        out.clear();
        out.performative = Performative::kRequest;
        out.sender = self;
        (void)out.receivers.add(nav);
        TermWriter w{out.content};
        (void)w.open();
        (void)w.symbol("slow-down");
        (void)w.real(0.5);
        (void)w.close();
        (void)w.finish();
        if (to_nav->try_push(out)) {
          ++requests;
        } else {
          ++refused;
        }
      }
    }
    for (int i = 0; i < 4 && replies->try_pop(in); ++i) {
      if (in.performative == Performative::kAgree) ++agrees;
    }
    tc.alive();
  }
};

struct Nav {
  AgentId self{}, sentry{};
  Inbox* inbox{nullptr};
  Inbox* to_sentry{nullptr};
  AclMessage in{}, out{};
  std::uint64_t agreed{0}, refused{0};
  void step(TaskContext& tc) noexcept {
    for (int i = 0; i < 8 && inbox->try_pop(in); ++i) {
      out.clear();
      out.performative = Performative::kAgree;
      out.sender = self;
      (void)out.receivers.add(sentry);
      out.content = in.content;
      if (!marca::acl::set_timestamp(out, tc.now_ns() / 1'000'000)) continue;
      if (to_sentry->try_push(out)) {
        ++agreed;
      } else {
        ++refused;
      }
    }
    tc.alive();
  }
};

struct Idle {
  std::uint64_t runs{0};
  void step(TaskContext& tc) noexcept {
    ++runs;
    tc.alive();
  }
};

TEST(ExecutiveAlloc, ThousandsOfCyclesWithMessagesAllocateNothing) {
  // --- everything is built here, before start() ---
  static marca::acl::AgentDirectory directory;
  const AgentId sensor_id = *directory.intern("sensor");
  const AgentId sentry_id = *directory.intern("sentry");
  const AgentId nav_id = *directory.intern("nav");
  static Inbox sensor_to_sentry, sentry_to_nav, nav_to_sentry;
  static Sensor sensor;
  static Sentry sentry;
  static Nav nav;
  static Idle idle;
  sensor = Sensor{sensor_id, sentry_id, &sensor_to_sentry};
  sentry.self = sentry_id;
  sentry.nav = nav_id;
  sentry.inbox = &sensor_to_sentry;
  sentry.replies = &nav_to_sentry;
  sentry.to_nav = &sentry_to_nav;
  nav.self = nav_id;
  nav.sentry = sentry_id;
  nav.inbox = &sentry_to_nav;
  nav.to_sentry = &nav_to_sentry;

  const TaskTable<4> table{{
      make_task<&Sensor::step>("sensor", 1, 800, sensor),
      make_task<&Sentry::step>("sentry", 1, 800, sentry),
      make_task<&Nav::step>("nav", 2, 800, nav),
      make_task<&Idle::step>("idle", 10, 800, idle),
  }};
  // 2025-01-01T00:00:00Z on the simulated clock, so X-timestamps are real dates.
  static SimClock clock{1'735'689'600'000LL * 1'000'000};
  clock.set_wake_delay_ns(12'000);
  static NullCycleIo io;
  static FakeWatchdog watchdog;
  static Executive<4> ex{table, clock, io, watchdog};
  ASSERT_TRUE(ex.configure({1'000'000, 0, 3}).ok());
  ASSERT_TRUE(ex.start());

  // --- the real-time part ---
  const Counts before = snapshot();
  const std::uint64_t ran = ex.run_cycles(5000);
  const Counts after = snapshot();

  EXPECT_EQ(after.news - before.news, 0u) << "operator new during the cycles";
  EXPECT_EQ(after.deletes - before.deletes, 0u) << "operator delete during the cycles";
  EXPECT_EQ(after.allocs - before.allocs, 0u) << "malloc family during the cycles";
  EXPECT_EQ(after.frees - before.frees, 0u) << "free during the cycles";

  // The cycles did real work: messages flowed both ways, supervision and the
  // watchdog ran, nothing was refused or malformed.
  EXPECT_EQ(ran, 5000u);
  EXPECT_EQ(sensor.sent, 5000u);
  EXPECT_EQ(sensor.build_errors, 0u);
  EXPECT_EQ(sentry.informs, 5000u);
  EXPECT_GT(sentry.requests, 500u);
  EXPECT_EQ(nav.agreed, sentry.requests);
  EXPECT_GE(sentry.agrees + 8, nav.agreed);
  EXPECT_GT(sentry.agrees, 500u);
  EXPECT_EQ(sensor.refused + sentry.refused + nav.refused, 0u);
  EXPECT_EQ(idle.runs, 500u);
  EXPECT_EQ(watchdog.pets(), 5000u);
  EXPECT_EQ(ex.supervisor().global_state(), SupervisionState::kOk);
  EXPECT_EQ(ex.latency().count(), 5000u);
  EXPECT_EQ(ex.latency().max_ns(), 12'000);

  // The counters do see allocations (so the zero above is meaningful).
  const Counts probe_before = snapshot();
  const std::string report = format_text(make_report(ex));
  const Counts probe_after = snapshot();
  EXPECT_FALSE(report.empty());
  EXPECT_GT(probe_after.news - probe_before.news, 0u);
#ifdef ALLOC_COUNT_MALLOC
  EXPECT_GT(probe_after.allocs - probe_before.allocs, 0u);
  // volatile: the compiler may otherwise elide a malloc/free pair entirely.
  void* volatile p = std::malloc(16);
  std::free(p);
  EXPECT_GT(snapshot().frees, probe_after.frees);
#endif
}

TEST(ExecutiveAlloc, DemoAgentsOverTheAclBusAllocateNothing) {
  namespace demo = marca::cli::demo;
  auto sys = std::make_unique<demo::DemoSystem>();
  ASSERT_TRUE(sys->wire(0));
  sys->bus.enable_tap(false);
  // 1 ms period, 12 us wake-up latency, every task takes 20 us.
  static SimClock clock{1'735'689'600'000LL * 1'000'000};
  clock.set_wake_delay_ns(12'000);
  static NullCycleIo io;
  static FakeWatchdog watchdog;
  auto ex = std::make_unique<Executive<4>>(sys->table(1000), clock, io, watchdog);
  ASSERT_TRUE(ex->configure({1'000'000, 0, 5}).ok());
  ASSERT_TRUE(ex->start());

  const Counts before = snapshot();
  const std::uint64_t ran = ex->run_cycles(6000);  // three sensor sweeps of 2 s
  const Counts after = snapshot();
  EXPECT_EQ(after.news - before.news, 0u);
  EXPECT_EQ(after.deletes - before.deletes, 0u);
  EXPECT_EQ(after.allocs - before.allocs, 0u);
  EXPECT_EQ(after.frees - before.frees, 0u);

  EXPECT_EQ(ran, 6000u);
  EXPECT_EQ(sys->sensor.stats.sent, 6000u);
  EXPECT_EQ(sys->sentry.stats.received, 6000u + sys->sentry.agrees);
  // The range crosses 800 mm twice per 2 s sweep: slow-down, resume, ...
  EXPECT_GE(sys->sentry.requests, 5u);
  EXPECT_EQ(sys->sentry.agrees, sys->sentry.requests);
  EXPECT_EQ(sys->monitor.stats.received, sys->sentry.requests);
  EXPECT_EQ(sys->sensor.stats.refused + sys->sentry.stats.refused + sys->nav.stats.refused, 0u);
  EXPECT_EQ(sys->sentry.stats.malformed + sys->nav.stats.malformed + sys->monitor.stats.malformed, 0u);
  EXPECT_EQ(sys->sensor.stats.build_errors + sys->sentry.stats.build_errors + sys->nav.stats.build_errors, 0u);
  EXPECT_EQ(watchdog.pets(), 6000u);
  EXPECT_EQ(ex->supervisor().global_state(), SupervisionState::kOk);
  EXPECT_FALSE(ex->safe_stop_requested());
}

}  // namespace
