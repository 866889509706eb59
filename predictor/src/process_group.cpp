#include "actseq/predictor/process_group.hpp"

#include <fmt/format.h>

#include <cmath>

#include "actseq/core/error.hpp"
#include "actseq/core/parse.hpp"

namespace actseq::predictor {

namespace {

constexpr unsigned kMaxWorld = 4096;

}  // namespace

Rendezvous parse_rendezvous(const std::string& text, const std::string& option) {
  const auto refuse = [&](const std::string& why) {
    return ConfigError(
        fmt::format("{} '{}': {} (expected tcp://HOST:PORT or file:///ABSOLUTE/PATH)", option, text, why));
  };
  Rendezvous r;
  if (text.starts_with("file://")) {
    r.kind = Rendezvous::Kind::file;
    r.path = text.substr(7);
    if (!r.path.starts_with('/')) throw refuse("the path is not absolute");
    return r;
  }
  if (!text.starts_with("tcp://")) throw refuse("unknown scheme");
  const std::string address = text.substr(6);
  const std::size_t colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0) throw refuse("no HOST:PORT");
  r.host = address.substr(0, colon);
  if (r.host.starts_with('[')) {
    if (!r.host.ends_with(']') || r.host.size() < 3) throw refuse("unbalanced [ ] around the IPv6 host");
    r.host = r.host.substr(1, r.host.size() - 2);
  }
  const std::optional<std::int64_t> port = parse_int(address.substr(colon + 1));
  if (!port || *port < 1 || *port > 65535) throw refuse("the port must be 1..65535");
  r.port = static_cast<std::uint16_t>(*port);
  return r;
}

void WorldSpec::validate() const {
  if (size < 1 || size > kMaxWorld)
    throw ConfigError(fmt::format("--world-size must be in 1..{} (got {})", kMaxWorld, size));
  if (rank >= size) throw ConfigError(fmt::format("--rank {} is not below --world-size {}", rank, size));
  if (!std::isfinite(timeout_s) || timeout_s <= 0)
    throw ConfigError(fmt::format("the rendezvous timeout must be positive (got {} s)", timeout_s));
  if (size > 1) {
    if (rendezvous.empty())
      throw ConfigError("--world-size > 1 needs a rendezvous (--rendezvous, or --master-addr / MASTER_ADDR)");
    (void)parse_rendezvous(rendezvous);
  }
}

}  // namespace actseq::predictor
