// marca-fw as a systemd service: the feeder passes the loop's pets on only
// while they advance, sd_notify's datagrams reach a notify socket as systemd
// would receive them, and marca-fw itself tells systemd why it could not start.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "marca/controller/service.hpp"

namespace {

using marca::controller::ServiceNotifier;
using marca::controller::WatchdogFeeder;

// A datagram socket standing in for systemd's notify socket.
struct NotifySocket {
  int fd{-1};
  std::string path;
  NotifySocket() {
    path = ::testing::TempDir() + "marca_notify_" + std::to_string(getpid());
    ::unlink(path.c_str());
    fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    timeval tv{2, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~NotifySocket() {
    ::close(fd);
    ::unlink(path.c_str());
  }
  std::string next() {
    std::array<char, 4096> buf{};
    const ssize_t n = ::recv(fd, buf.data(), buf.size(), 0);
    return n > 0 ? std::string(buf.data(), static_cast<std::size_t>(n)) : std::string();
  }
};

TEST(Service, TheFeederFeedsOnlyWhileTheLoopsPetsAdvance) {
  marca::rt::WatchdogGate gate;
  int fed = 0;
  WatchdogFeeder feeder(gate, std::chrono::milliseconds(10), [&] { ++fed; });
  EXPECT_FALSE(feeder.look());  // nothing petted yet: withheld
  gate.pet();
  EXPECT_TRUE(feeder.look());
  EXPECT_FALSE(feeder.look());  // frozen loop, or supervision not OK: no pets, no feed
  EXPECT_FALSE(feeder.look());
  gate.pet();
  gate.pet();
  EXPECT_TRUE(feeder.look());
  EXPECT_EQ(fed, 2);
  EXPECT_EQ(feeder.feeds(), 2U);
  EXPECT_EQ(feeder.withheld(), 3U);
}

TEST(Service, NotificationsReachTheNotifySocketAsSystemdReadsThem) {
  NotifySocket sock;
  ASSERT_EQ(::setenv("NOTIFY_SOCKET", sock.path.c_str(), 1), 0);
  ASSERT_EQ(::setenv("WATCHDOG_USEC", "2000000", 1), 0);
  ASSERT_EQ(::setenv("WATCHDOG_PID", std::to_string(getpid()).c_str(), 1), 0);
  ServiceNotifier n;
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  ::unsetenv("WATCHDOG_PID");
  ASSERT_TRUE(n.enabled());
  EXPECT_EQ(n.watchdog_usec(), 2'000'000U);
  // The socket was named when n was made; sd_notify reads the variable itself,
  // so set it again around each call.
  ASSERT_EQ(::setenv("NOTIFY_SOCKET", sock.path.c_str(), 1), 0);
  EXPECT_TRUE(n.extend_timeout(15'000'000, "mode marca: bring-up"));
  EXPECT_EQ(sock.next(), "EXTEND_TIMEOUT_USEC=15000000\nSTATUS=mode marca: bring-up");
  EXPECT_TRUE(n.ready("mode marca: running"));
  EXPECT_EQ(sock.next(), "READY=1\nSTATUS=mode marca: running");
  EXPECT_TRUE(n.watchdog());
  EXPECT_EQ(sock.next(), "WATCHDOG=1");
  EXPECT_TRUE(n.stopping("mode marca: stopping"));
  EXPECT_EQ(sock.next(), "STOPPING=1\nSTATUS=mode marca: stopping");
  ::unsetenv("NOTIFY_SOCKET");
  EXPECT_EQ(n.sent(), 4U);
}

TEST(Service, WithoutSystemdEveryNotificationIsANoOp) {
  ::unsetenv("NOTIFY_SOCKET");
  ServiceNotifier n;
  EXPECT_FALSE(n.enabled());
  EXPECT_FALSE(n.ready("x"));
  EXPECT_EQ(n.sent(), 0U);
}

TEST(Service, MarcaFwTellsSystemdWhyItCouldNotStart) {
  NotifySocket sock;
  const std::string cmd = "NOTIFY_SOCKET=" + sock.path + " " + std::string(MARCA_FW_PATH) +
                          " --iface nosuchcan0 > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);  // the bus could not be brought up
  const std::string msg = sock.next();
  EXPECT_EQ(msg.rfind("STATUS=mode joystick: cannot open the CAN bus: ", 0), 0U) << msg;
  EXPECT_NE(msg.find("nosuchcan0"), std::string::npos) << msg;
}

}  // namespace
