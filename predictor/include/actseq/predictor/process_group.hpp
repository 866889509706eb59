// The processes of a data-parallel training run and the sums they exchange, over LibTorch's Gloo process group
// (c10d): a rendezvous through a TCP store (rank 0 serves it) or a file store on a shared file system, then
// in-place sums of float buffers across the ranks. Plain C++ here; c10d stays in process_group_gloo.cpp.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace actseq::predictor {

struct WorldSpec {
  unsigned rank = 0;
  unsigned size = 1;  // 1: a plain single-process run, no process group
  // "tcp://HOST:PORT" (rank 0 listens on PORT; HOST is its address as the other ranks reach it) or "file:///PATH"
  // (a file on a file system every rank sees; it must not exist before the run, or hold a finished run's keys).
  std::string rendezvous;
  // The network interface Gloo sends on (e.g. "eth0", "ib0"); empty: loopback when HOST is a loopback address,
  // else the interface of this machine's host name.
  std::string interface_name;
  double timeout_s = 1800;  // for the rendezvous and each collective (rank 0 validates while the others wait)
  // ConfigError naming the option: rank < size, size 1..4096, a tcp:// or file:// rendezvous when size > 1, a
  // positive timeout.
  void validate() const;
};

// A rendezvous address taken apart: tcp://HOST:PORT (HOST a name, an IPv4 address or [IPv6]) or file:///PATH.
struct Rendezvous {
  enum class Kind : std::uint8_t { tcp, file };
  Kind kind = Kind::tcp;
  std::string host;  // tcp: without brackets
  std::uint16_t port = 0;
  std::string path;  // file: absolute
};
// ConfigError naming `option` and the text for anything else (no scheme, a port outside 1..65535, a relative path).
Rendezvous parse_rendezvous(const std::string& text, const std::string& option = "--rendezvous");

class ProcessGroup {
 public:
  // Joins the other ranks (blocks until all `world.size` have arrived). ConfigError for an invalid spec; ExternalError
  // naming the rendezvous when the store or Gloo fail (a timeout, a port in use, an unreachable host), and when this
  // build has no Gloo (the libgloo-dev headers were missing at configure time).
  explicit ProcessGroup(const WorldSpec& world);
  ProcessGroup(ProcessGroup&&) noexcept;
  ProcessGroup& operator=(ProcessGroup&&) noexcept;
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;
  ~ProcessGroup();

  unsigned rank() const;
  unsigned size() const;
  // Every rank's `values` replaced by the element-wise sum over the ranks (all ranks pass the same length).
  void sum(std::span<float> values);
  void sum(std::span<double> values);
  // Whether every rank passed true: the ranks' agreement after a step that may fail on some of them.
  bool all(bool mine);

 private:
  struct Parts;  // the c10d store and process group
  std::unique_ptr<Parts> parts_;
};

}  // namespace actseq::predictor
