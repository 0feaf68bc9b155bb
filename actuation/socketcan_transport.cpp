#include "actuation/socketcan_transport.h"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace chicane::actuation {

namespace {

std::string Errno(int e) { return std::string(std::strerror(e)) + ", errno " + std::to_string(e); }

int TimeoutMs(double timeout_s) {
  if (!(timeout_s > 0.0)) return 0;
  return static_cast<int>(std::ceil(timeout_s * 1000.0));
}

}  // namespace

void ToLinuxCanFrame(const CanFrame& in, void* out_ptr) noexcept {
  can_frame out{};
  if (in.error) {
    out.can_id = (in.id & CAN_ERR_MASK) | CAN_ERR_FLAG;
  } else if (in.extended) {
    out.can_id = (in.id & CAN_EFF_MASK) | CAN_EFF_FLAG;
  } else {
    out.can_id = in.id & CAN_SFF_MASK;
  }
  if (in.rtr) out.can_id |= CAN_RTR_FLAG;
  out.can_dlc = in.len > 8 ? 8 : in.len;
  std::memcpy(out.data, in.data.data(), 8);
  std::memcpy(out_ptr, &out, sizeof out);
}

void FromLinuxCanFrame(const void* in_ptr, CanFrame* out) noexcept {
  can_frame in{};
  std::memcpy(&in, in_ptr, sizeof in);
  out->error = (in.can_id & CAN_ERR_FLAG) != 0;
  out->extended = !out->error && (in.can_id & CAN_EFF_FLAG) != 0;
  out->rtr = (in.can_id & CAN_RTR_FLAG) != 0;
  out->id = out->error ? (in.can_id & CAN_ERR_MASK) : (out->extended ? (in.can_id & CAN_EFF_MASK) : (in.can_id & CAN_SFF_MASK));
  out->len = in.can_dlc > 8 ? 8 : in.can_dlc;
  out->data.fill(0);
  std::memcpy(out->data.data(), in.data, out->len);
}

FdCanTransport::FdCanTransport(int fd) : fd_(fd) {}

FdCanTransport::~FdCanTransport() {
  if (fd_ >= 0) close(fd_);
}

TransportStatus FdCanTransport::Send(const CanFrame& frame) noexcept {
  can_frame f{};
  ToLinuxCanFrame(frame, &f);
  const ssize_t n = send(fd_, &f, sizeof f, MSG_NOSIGNAL);
  if (n == static_cast<ssize_t>(sizeof f)) {
    counters_.sent.fetch_add(1);
    return TransportStatus::kOk;
  }
  counters_.send_errors.fetch_add(1);
  if (n < 0 && (errno == EPIPE || errno == ECONNRESET || errno == ENOTCONN)) return TransportStatus::kClosed;
  if (n < 0 && (errno == ENOBUFS || errno == EAGAIN)) {
    counters_.dropped.fetch_add(1);
    return TransportStatus::kDropped;
  }
  return TransportStatus::kError;
}

TransportStatus FdCanTransport::Receive(CanFrame* frame, double timeout_s) noexcept {
  pollfd p{fd_, POLLIN, 0};
  const int r = poll(&p, 1, TimeoutMs(timeout_s));
  if (r == 0) return TransportStatus::kTimeout;
  if (r < 0) {
    if (errno == EINTR) return TransportStatus::kTimeout;
    counters_.receive_errors.fetch_add(1);
    return TransportStatus::kError;
  }
  can_frame f{};
  iovec iov{&f, sizeof f};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = recvmsg(fd_, &msg, 0);
  if (n == 0) return TransportStatus::kClosed;
  if (n < 0) {
    counters_.receive_errors.fetch_add(1);
    return TransportStatus::kError;
  }
  if (n != static_cast<ssize_t>(sizeof f)) {
    counters_.malformed.fetch_add(1);
    return TransportStatus::kError;
  }
  FromLinuxCanFrame(&f, frame);
  frame->t_s = -1.0;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMP) {
      timeval tv{};
      std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
      frame->t_s = static_cast<double>(tv.tv_sec) + 1e-6 * static_cast<double>(tv.tv_usec);
    }
  }
  if (frame->t_s < 0.0) frame->t_s = WallClockSeconds();
  counters_.received.fetch_add(1);
  return TransportStatus::kOk;
}

namespace {

int OpenCanSocket(const SocketCanOptions& o) {
  const std::string what = "SocketCAN interface '" + o.interface + "': ";
  if (o.interface.empty() || o.interface.size() >= IFNAMSIZ) throw std::runtime_error(what + "invalid interface name");
  const unsigned index = if_nametoindex(o.interface.c_str());
  if (index == 0) {
    throw std::runtime_error(what + "does not exist (" + Errno(errno) +
                             "); check `ip link show`, or create a virtual one: `ip link add dev vcan0 type vcan`");
  }
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    const int e = errno;
    if (e == EAFNOSUPPORT || e == EPROTONOSUPPORT)
      throw std::runtime_error(what + "this kernel has no CAN support: socket(PF_CAN, SOCK_RAW, CAN_RAW) failed (" + Errno(e) +
                               "); load the modules (`modprobe can_raw`) or use the UDP transport for software-in-the-loop runs");
    throw std::runtime_error(what + "socket(PF_CAN) failed (" + Errno(e) + ")");
  }
  auto fail = [&](const std::string& step) {
    const int e = errno;
    close(fd);
    throw std::runtime_error(what + step + " failed (" + Errno(e) + ")");
  };
  if (!o.filters.empty()) {
    std::vector<can_filter> f(o.filters.size());
    for (std::size_t i = 0; i < f.size(); ++i) {
      const CanFilter& in = o.filters[i];
      f[i].can_id = in.extended ? ((in.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (in.id & CAN_SFF_MASK);
      f[i].can_mask = (in.mask & (in.extended ? CAN_EFF_MASK : CAN_SFF_MASK)) | CAN_EFF_FLAG | CAN_RTR_FLAG;
    }
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, f.data(), static_cast<socklen_t>(f.size() * sizeof(can_filter))) != 0)
      fail("setsockopt(CAN_RAW_FILTER)");
  }
  const can_err_mask_t err_mask = o.receive_error_frames ? CAN_ERR_MASK : 0;
  if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) != 0) fail("setsockopt(CAN_RAW_ERR_FILTER)");
  const int own = o.receive_own_messages ? 1 : 0;
  if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own) != 0) fail("setsockopt(CAN_RAW_RECV_OWN_MSGS)");
  if (o.kernel_timestamps) {
    const int on = 1;
    if (setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) != 0) fail("setsockopt(SO_TIMESTAMP)");
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) fail("bind (is it a CAN interface, and up?)");
  return fd;
}

}  // namespace

SocketCanTransport::SocketCanTransport(const SocketCanOptions& options) : FdCanTransport(OpenCanSocket(options)) {}

std::pair<std::unique_ptr<FdCanTransport>, std::unique_ptr<FdCanTransport>> CreateCanFramePair() {
  int fds[2] = {-1, -1};
  if (socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fds) != 0)
    throw std::runtime_error("socketpair(AF_UNIX, SOCK_SEQPACKET) failed (" + Errno(errno) + ")");
  const int on = 1;
  for (int fd : fds) setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on);  // best effort
  return {std::make_unique<FdCanTransport>(fds[0]), std::make_unique<FdCanTransport>(fds[1])};
}

}  // namespace chicane::actuation
