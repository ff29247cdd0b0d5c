#include "capture/thread_name.hpp"

#include <pthread.h>

#include <string>

namespace graspd::capture {

void name_this_thread(std::string_view name) {
  const std::string cut(name.substr(0, 15));
  (void)pthread_setname_np(pthread_self(), cut.c_str());  // only ERANGE, which the cut rules out
}

}  // namespace graspd::capture
