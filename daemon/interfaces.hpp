// The server's two seams, the capture pipeline's (capture/interfaces.hpp): EventSink, where the pipeline publishes
// what clients subscribe to, and ControlHandler, which answers clients' control requests; and the handler of a
// graspd with no pipeline.
#pragma once

#include "capture/interfaces.hpp"
#include "graspd/v1/graspd.pb.h"

namespace graspd::daemon {

using capture::ControlHandler;
using capture::EventSink;

// The handler of a graspd with no pipeline attached: every control request is answered NOT_AVAILABLE, saying so.
class NoPipelineControlHandler final : public ControlHandler {
 public:
  void handle(const graspd::v1::ClientMessage& request, graspd::v1::Reply& reply) override;
  void fill_status(graspd::v1::ServerStatus& status) override;
};

}  // namespace graspd::daemon
