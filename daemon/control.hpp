// ControlRouter: the server's ControlHandler before and after the pipeline exists. The server is built first
// (the pipeline publishes into it), so control requests go through this router, which forwards to the attached
// handler and answers like NoPipelineControlHandler while none is attached.
#pragma once

#include <atomic>

#include "daemon/interfaces.hpp"

namespace graspd::daemon {

class ControlRouter final : public ControlHandler {
 public:
  void attach(ControlHandler* handler) { handler_.store(handler); }  // nullptr detaches
  void handle(const graspd::v1::ClientMessage& request, graspd::v1::Reply& reply) override {
    if (ControlHandler* h = handler_.load()) return h->handle(request, reply);
    none_.handle(request, reply);
  }
  void fill_status(graspd::v1::ServerStatus& status) override {
    if (ControlHandler* h = handler_.load()) return h->fill_status(status);
    none_.fill_status(status);
  }

 private:
  std::atomic<ControlHandler*> handler_{nullptr};
  NoPipelineControlHandler none_;
};

}  // namespace graspd::daemon
