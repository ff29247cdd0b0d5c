// NoPipelineControlHandler: honest answers from a daemon that serves the protocol without devices.
#include "daemon/interfaces.hpp"

namespace graspd::daemon {

void NoPipelineControlHandler::handle(const graspd::v1::ClientMessage& request, graspd::v1::Reply& reply) {
  auto* e = reply.mutable_error();
  e->set_code(graspd::v1::ERROR_NOT_AVAILABLE);
  e->set_message("no device pipeline is attached to this graspd: '" +
                 std::string(graspd::v1::ClientMessage::descriptor()->FindFieldByNumber(request.body_case())
                                 ? graspd::v1::ClientMessage::descriptor()->FindFieldByNumber(request.body_case())->name()
                                 : "request") +
                 "' cannot be carried out");
}

void NoPipelineControlHandler::fill_status(graspd::v1::ServerStatus& status) { status.set_pipeline_running(false); }

}  // namespace graspd::daemon
