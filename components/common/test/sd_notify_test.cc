#include "components/common/core/sd_notify.h"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <string>

namespace ralc::common {
namespace {

// A bound unix datagram socket, as systemd's notify socket: a path, or abstract ("@name").
class NotifySocket {
 public:
  explicit NotifySocket(const std::string& name) : name_(name) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::memcpy(addr.sun_path, name.data(), name.size());
    if (name[0] == '@') addr.sun_path[0] = '\0';
    if (name[0] == '/') unlink(name.c_str());
    bound_ = bind(fd_, reinterpret_cast<const sockaddr*>(&addr),
                  static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name.size())) == 0;
    timeval tv{2, 0};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    setenv("NOTIFY_SOCKET", name.c_str(), 1);
  }
  ~NotifySocket() {
    unsetenv("NOTIFY_SOCKET");
    close(fd_);
    if (name_[0] == '/') unlink(name_.c_str());
  }
  bool bound() const { return bound_; }
  std::string Receive() {
    char buf[512];
    const ssize_t n = recv(fd_, buf, sizeof buf, 0);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  }

 private:
  std::string name_;
  int fd_ = -1;
  bool bound_ = false;
};

TEST(SdNotify, WithoutNotifySocketNothingIsSent) {
  unsetenv("NOTIFY_SOCKET");
  EXPECT_FALSE(SdNotifyEnabled());
  EXPECT_FALSE(SdNotify("READY=1"));
}

TEST(SdNotify, SendsToAPathSocket) {
  NotifySocket s("/tmp/ralc_sd_notify_test_" + std::to_string(getpid()));
  ASSERT_TRUE(s.bound());
  EXPECT_TRUE(SdNotifyEnabled());
  EXPECT_TRUE(SdNotify("READY=1\nSTATUS=active"));
  EXPECT_EQ(s.Receive(), "READY=1\nSTATUS=active");
  EXPECT_TRUE(SdNotify("WATCHDOG=1"));
  EXPECT_EQ(s.Receive(), "WATCHDOG=1");
}

TEST(SdNotify, SendsToAnAbstractSocketAndToleratesAGoneOne) {
  {
    NotifySocket s("@ralc_sd_notify_test_" + std::to_string(getpid()));
    ASSERT_TRUE(s.bound());
    EXPECT_TRUE(SdNotify("WATCHDOG=1"));
    EXPECT_EQ(s.Receive(), "WATCHDOG=1");
  }
  setenv("NOTIFY_SOCKET", "/nonexistent/notify", 1);
  EXPECT_FALSE(SdNotify("READY=1")) << "systemd gone: false, no error";
  setenv("NOTIFY_SOCKET", "relative/path", 1);
  EXPECT_FALSE(SdNotify("READY=1"));
  unsetenv("NOTIFY_SOCKET");
}

}  // namespace
}  // namespace ralc::common
