// Names of transport outcomes, for messages.
#include "drivers/transport/transport.hpp"

namespace graspd::drivers::transport {

const char* to_string(IoStatus s) {
  switch (s) {
    case IoStatus::ok: return "ok";
    case IoStatus::timeout: return "timeout";
    case IoStatus::gone: return "device gone";
    case IoStatus::error: return "error";
  }
  return "?";
}

}  // namespace graspd::drivers::transport
