#include "stereonav/hal/socketcan/socketcan_bus.h"

#include <linux/can/raw.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "stereonav/hal/socketcan/socketcan_frames.h"

namespace stereonav::hal {
namespace {

// Error frames drained per receive() call before returning kWouldBlock, so a storm of them cannot
// hold the control loop.
constexpr int kMaxErrorFramesPerReceive = 64;

}  // namespace

SocketCanBus::SocketCanBus(const Clock& clock, SocketCanOptions options)
    : clock_(clock), options_(options) {}

SocketCanBus::~SocketCanBus() { close(); }

void SocketCanBus::set_error(const char* what, int err) {
  std::snprintf(error_, sizeof(error_), "CAN interface '%s': %s: %s", ifname_, what,
                std::strerror(err));
}

int SocketCanBus::open_socket(const char* interface) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int err = errno;
    if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT) {
      std::snprintf(error_, sizeof(error_),
                    "CAN interface '%s': this kernel does not support AF_CAN sockets (%s); "
                    "load the can and can-raw modules",
                    interface, std::strerror(err));
    } else {
      set_error("socket(AF_CAN)", err);
    }
    return -1;
  }
  const unsigned index = ::if_nametoindex(interface);
  if (index == 0) {
    set_error("no such network interface", errno);
    ::close(fd);
    return -1;
  }
  const can_err_mask_t mask = socketcan::kErrorMask;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof(mask)) != 0) {
    set_error("setsockopt(CAN_RAW_ERR_FILTER)", errno);
    ::close(fd);
    return -1;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    set_error("bind", errno);
    ::close(fd);
    return -1;
  }
  return fd;
}

bool SocketCanBus::open(const char* interface) {
  close();
  error_[0] = '\0';
  std::snprintf(ifname_, sizeof(ifname_), "%s", interface);
  if (std::strlen(interface) >= IFNAMSIZ) {
    std::snprintf(error_, sizeof(error_), "CAN interface '%s': name longer than %d characters",
                  interface, IFNAMSIZ - 1);
    return false;
  }
  fd_ = open_socket(interface);
  if (fd_ < 0) return false;
  need_reopen_ = false;
  state_ = CanBusState::kActive;
  return true;
}

void SocketCanBus::adopt(int fd, const char* name) {
  close();
  std::snprintf(ifname_, sizeof(ifname_), "%s", name);
  fd_ = fd;
  need_reopen_ = false;
  state_ = CanBusState::kActive;
}

void SocketCanBus::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  state_ = CanBusState::kDown;
}

void SocketCanBus::note_failure(int err) {
  if (socketcan::status_for_errno(err) != CanStatus::kDown) return;
  if (state_ != CanBusState::kDown) next_check_ns_ = clock_.now_ns() + options_.recheck_interval_ns;
  state_ = CanBusState::kDown;
  if (socketcan::interface_gone(err)) need_reopen_ = true;
}

void SocketCanBus::maybe_recover() {
  if (state_ == CanBusState::kActive || state_ == CanBusState::kErrorWarning ||
      state_ == CanBusState::kErrorPassive)
    return;
  const std::int64_t now = clock_.now_ns();
  if (now < next_check_ns_) return;
  next_check_ns_ = now + options_.recheck_interval_ns;
  if (need_reopen_ || fd_ < 0) {
    if (!options_.reopen || ifname_[0] == '\0') return;
    const int fd = open_socket(ifname_);
    if (fd < 0) return;  // still gone; error_ says why
    if (fd_ >= 0) ::close(fd_);
    fd_ = fd;
    need_reopen_ = false;
    ++reopens_;
    error_[0] = '\0';
  }
  // The link counts as usable when it is administratively up and has carrier (a CAN controller in
  // bus-off drops its carrier until it restarts).
  ifreq req{};
  std::snprintf(req.ifr_name, sizeof(req.ifr_name), "%s", ifname_);
  if (::ioctl(fd_, SIOCGIFFLAGS, &req) == 0 && (req.ifr_flags & IFF_UP) &&
      (req.ifr_flags & IFF_RUNNING)) {
    state_ = CanBusState::kActive;
  }
}

CanStatus SocketCanBus::send(const CanFrame& frame) {
  maybe_recover();
  if (fd_ < 0) {
    ++counters_.dropped;
    return CanStatus::kDown;
  }
  if (state_ == CanBusState::kBusOff) {
    ++counters_.dropped;
    return CanStatus::kBusOff;
  }
  can_frame out;
  if (!socketcan::to_kernel(frame, out)) {
    ++counters_.dropped;
    ++counters_.tx_errors;
    return CanStatus::kError;
  }
  const ssize_t n = ::send(fd_, &out, sizeof(out), MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n == static_cast<ssize_t>(sizeof(out))) {
    ++counters_.sent;
    if (state_ == CanBusState::kDown) state_ = CanBusState::kActive;  // it went through: link is back
    return CanStatus::kOk;
  }
  const int err = n < 0 ? errno : EIO;
  ++counters_.dropped;
  const CanStatus status = socketcan::status_for_errno(err);
  if (status != CanStatus::kWouldBlock) ++counters_.tx_errors;
  note_failure(err);
  return status;
}

CanStatus SocketCanBus::receive(CanFrame& frame) {
  maybe_recover();
  if (fd_ < 0) return CanStatus::kDown;
  for (int i = 0; i < kMaxErrorFramesPerReceive; ++i) {
    can_frame in;
    const ssize_t n = ::recv(fd_, &in, sizeof(in), MSG_DONTWAIT);
    if (n < 0) {
      const int err = errno;
      const CanStatus status = socketcan::status_for_errno(err);
      if (status == CanStatus::kWouldBlock) {
        return state_ == CanBusState::kDown ? CanStatus::kDown : CanStatus::kWouldBlock;
      }
      ++counters_.rx_errors;
      note_failure(err);
      return status;
    }
    if (n != static_cast<ssize_t>(sizeof(in))) {  // not a classic frame (CAN FD is not enabled)
      ++counters_.rx_errors;
      return CanStatus::kError;
    }
    if (in.can_id & CAN_ERR_FLAG) {
      socketcan::apply_error_frame(in, state_, counters_);
      if (state_ == CanBusState::kBusOff)
        next_check_ns_ = clock_.now_ns() + options_.recheck_interval_ns;
      continue;
    }
    socketcan::from_kernel(in, frame);
    ++counters_.received;
    if (state_ == CanBusState::kDown) state_ = CanBusState::kActive;
    return CanStatus::kOk;
  }
  return CanStatus::kWouldBlock;
}

}  // namespace stereonav::hal
