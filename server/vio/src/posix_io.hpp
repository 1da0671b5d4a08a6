#pragma once
// Private POSIX helpers shared by the socket transports.

#include <chrono>
#include <cstdint>
#include <string>

namespace hitch::vio::detail {

/// CLOCK_MONOTONIC now, ns: the clock of CanFrame::timestamp_ns and of all deadlines.
[[nodiscard]] std::int64_t monotonic_now_ns() noexcept;

/// The CLOCK_MONOTONIC deadline `timeout` from now (a negative timeout means "now").
[[nodiscard]] inline std::int64_t deadline_after_ns(std::chrono::nanoseconds timeout) noexcept {
  return monotonic_now_ns() + (timeout.count() > 0 ? timeout.count() : 0);
}

/// Wait until `fd` is readable or `deadline_ns` (CLOCK_MONOTONIC) passes, retrying on EINTR.
/// ppoll() rather than poll() because poll() only takes milliseconds.
/// Returns 1 if readable (or hung up), 0 on timeout, -1 with errno set on failure.
[[nodiscard]] int wait_readable(int fd, std::int64_t deadline_ns) noexcept;

/// Owns a file descriptor; closes it on destruction.
class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) noexcept : fd_(fd) {}
  UniqueFd(UniqueFd&& o) noexcept : fd_(o.release()) {}
  UniqueFd& operator=(UniqueFd&& o) noexcept;
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  ~UniqueFd();

  [[nodiscard]] int get() const noexcept { return fd_; }
  int release() noexcept {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }
  void reset() noexcept;

 private:
  int fd_ = -1;
};

/// Throws std::system_error(errno) with `what` (which should name the resource and the call).
[[noreturn]] void throw_errno(int error_number, const std::string& what);

}  // namespace hitch::vio::detail
