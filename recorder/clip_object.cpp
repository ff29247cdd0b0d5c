// The object a clip header records.
#include "recorder/clip_object.hpp"

namespace graspd::recorder {

core::Result<matcher::ObjectBox> clip_object(const graspd::v1::ClipHeader& h, const std::string& source) {
  if (h.object_center_m_size() != 3 || h.object_size_m_size() != 3) {
    return core::make_error(source + ": header: object_center_m and object_size_m need 3 values each");
  }
  matcher::ObjectBox box;
  box.center_m = {h.object_center_m(0), h.object_center_m(1), h.object_center_m(2)};
  box.size_m = {h.object_size_m(0), h.object_size_m(1), h.object_size_m(2)};
  box.margin_m = h.object_margin_m();
  if (auto why = matcher::margin_problem(box.margin_m)) {
    return core::make_error(source + ": header: object_margin_m " + std::string(*why));
  }
  return box;
}

}  // namespace graspd::recorder
