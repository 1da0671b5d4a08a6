#pragma once
/// \file
/// The one interface every CAN transport implements (SocketCAN, socketpair, UDP, the fault
/// injector), in the spirit of ros2_control's hardware interface: the control loop sees a frame
/// sink/source with a bus state, never a socket. No third-party type appears here.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string_view>

#include "hitch/vio/can_frame.hpp"

namespace hitch::vio {

/// Outcome of one send() or receive().
enum class IoStatus : std::uint8_t {
  kOk,            ///< The frame was written / `out` holds a received frame.
  kTimeout,       ///< receive(): nothing arrived within the timeout.
  kBufferFull,    ///< send(): the socket buffer is full; the frame was dropped (not blocked on).
  kPeerClosed,    ///< The other end is gone (socketpair EOF/EPIPE).
  kNotConnected,  ///< UDP listen mode before any peer has sent a datagram: no destination yet.
  kMalformed,     ///< receive(): a datagram/packet could not be decoded; it was discarded.
  kErrorFrame,    ///< receive(): an error frame arrived; state() holds the new bus state.
  kBusOff,        ///< send(): the controller is bus-off (ENETDOWN).
  kError,         ///< Any other system-call failure; see IoResult::error_number.
};

/// Result of send()/receive(). Never allocates: `message` points at static text.
struct IoResult {
  IoStatus status = IoStatus::kError;
  int error_number = 0;      ///< errno of the failed system call, else 0.
  std::string_view message;  ///< Static, human-readable detail (may be empty for kOk).

  [[nodiscard]] constexpr bool ok() const noexcept { return status == IoStatus::kOk; }
};
using SendResult = IoResult;
using ReceiveResult = IoResult;

/// CAN controller fault confinement state (ISO 11898-1 section 12.1.4), plus kDown for a
/// transport whose other end is gone.
enum class BusState : std::uint8_t {
  kErrorActive,   ///< Normal operation.
  kErrorWarning,  ///< An error counter reached 96: still active, but the bus is unhealthy.
  kErrorPassive,  ///< An error counter reached 128: the node may not signal errors actively.
  kBusOff,        ///< TX error counter above 255: the node is off the bus until restarted.
  kDown,          ///< Transport closed (peer gone); no frames will flow.
};

/// Cumulative counters since construction. A snapshot: reading it never blocks the I/O threads.
struct TransportStats {
  std::uint64_t frames_sent = 0;      ///< Frames handed to the OS successfully.
  std::uint64_t frames_received = 0;  ///< Data/remote frames delivered by receive().
  std::uint64_t errors = 0;           ///< Failed sends/receives and malformed input.
  std::uint64_t dropped = 0;          ///< Frames known lost: full buffers, sequence gaps,
                                      ///< kernel queue overflows, datagrams from strangers.
  std::uint64_t error_frames = 0;     ///< CAN error frames seen (SocketCAN, injected).
};

[[nodiscard]] std::string_view to_string(IoStatus status) noexcept;
[[nodiscard]] std::string_view to_string(BusState state) noexcept;

/// A CAN bus endpoint. Construction (opening) allocates and may throw std::system_error or
/// std::invalid_argument with a message naming the resource; after that, send() and receive()
/// do not throw and do not allocate. One thread may send while another receives; stats() and
/// state() may be read from any thread.
class CanTransport {
 public:
  virtual ~CanTransport() = default;
  CanTransport() = default;
  CanTransport(const CanTransport&) = delete;
  CanTransport& operator=(const CanTransport&) = delete;

  /// Queue one frame for transmission without blocking (a full buffer gives kBufferFull).
  /// Precondition: frame.dlc <= 8, id fits 29 (extended) or 11 bits; else kMalformed.
  virtual SendResult send(const CanFrame& frame) noexcept = 0;

  /// Wait up to `timeout` (0: just poll; negative counts as 0) for the next frame. On kOk,
  /// `out` holds it with `timestamp_ns` on CLOCK_MONOTONIC; otherwise `out` is unspecified.
  virtual ReceiveResult receive(CanFrame& out, std::chrono::nanoseconds timeout) noexcept = 0;

  /// Latest known bus state (from error frames or the transport's own health).
  [[nodiscard]] virtual BusState state() const noexcept = 0;

  [[nodiscard]] virtual TransportStats stats() const noexcept = 0;

  /// Short description for logs, e.g. "socketcan://can0"; valid for the object's lifetime.
  [[nodiscard]] virtual std::string_view name() const noexcept = 0;
};

namespace detail {

/// Lock-free counters shared by the implementations (relaxed: they are statistics, not
/// synchronisation).
struct StatsCounters {
  std::atomic<std::uint64_t> frames_sent{0};
  std::atomic<std::uint64_t> frames_received{0};
  std::atomic<std::uint64_t> errors{0};
  std::atomic<std::uint64_t> dropped{0};
  std::atomic<std::uint64_t> error_frames{0};

  static void bump(std::atomic<std::uint64_t>& c, std::uint64_t n = 1) noexcept {
    c.fetch_add(n, std::memory_order_relaxed);
  }
  [[nodiscard]] TransportStats snapshot() const noexcept {
    return {frames_sent.load(std::memory_order_relaxed),
            frames_received.load(std::memory_order_relaxed), errors.load(std::memory_order_relaxed),
            dropped.load(std::memory_order_relaxed), error_frames.load(std::memory_order_relaxed)};
  }
};

/// True if the frame can go on a classic CAN bus (dlc <= 8, id within 11/29 bits).
[[nodiscard]] constexpr bool is_valid_frame(const CanFrame& f) noexcept {
  return f.dlc <= kCanMaxDlc && f.id <= (f.extended ? 0x1FFFFFFFu : 0x7FFu);
}

}  // namespace detail
}  // namespace hitch::vio
