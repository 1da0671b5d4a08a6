#include "posix_io.hpp"

#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <ctime>
#include <system_error>

namespace hitch::vio::detail {

std::int64_t monotonic_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

int wait_readable(int fd, std::int64_t deadline_ns) noexcept {
  for (;;) {
    std::int64_t left_ns = deadline_ns - monotonic_now_ns();
    if (left_ns < 0) left_ns = 0;
    const timespec ts{static_cast<time_t>(left_ns / 1'000'000'000),
                      static_cast<long>(left_ns % 1'000'000'000)};
    pollfd pfd{fd, POLLIN, 0};
    const int n = ppoll(&pfd, 1, &ts, nullptr);
    if (n > 0) return 1;  // POLLIN, POLLHUP or POLLERR: the next read tells which
    if (n == 0) return 0;
    if (errno != EINTR) return -1;
  }
}

UniqueFd& UniqueFd::operator=(UniqueFd&& o) noexcept {
  if (this != &o) {
    reset();
    fd_ = o.release();
  }
  return *this;
}

UniqueFd::~UniqueFd() { reset(); }

void UniqueFd::reset() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void throw_errno(int error_number, const std::string& what) {
  throw std::system_error(error_number, std::generic_category(), what);
}

}  // namespace hitch::vio::detail
