// Internal: the SUNDIALS calls that changed between 6.x (Debian 12) and 7.x, in one place —
// context creation and the error handler — and the flag-name helper. Not installed.
#pragma once
#include <sundials/sundials_context.h>

#include <cstdlib>
#include <string>

namespace flexdyn {
namespace detail {

inline SUNContext sundials_context() {
  SUNContext ctx = nullptr;
#if SUNDIALS_VERSION_MAJOR >= 7
  SUNContext_Create(SUN_COMM_NULL, &ctx);
#else
  SUNContext_Create(nullptr, &ctx);
#endif
  return ctx;
}

/// Routes SUNDIALS' error messages into *sink instead of stderr. `set_handler` is the 6.x
/// per-solver setter (CVodeSetErrHandlerFn, IDASetErrHandlerFn); 7.x uses the context.
template <typename Setter>
int sundials_capture_errors(SUNContext ctx, void* mem, Setter set_handler, std::string* sink) {
#if SUNDIALS_VERSION_MAJOR >= 7
  (void)mem;
  (void)set_handler;
  return SUNContext_PushErrHandler(
      ctx,
      [](int, const char* func, const char*, const char* msg, SUNErrCode, void* data, SUNContext) {
        *static_cast<std::string*>(data) = std::string(func) + ": " + msg;
      },
      sink);
#else
  (void)ctx;
  return set_handler(
      mem,
      [](int, const char* module, const char* function, char* msg, void* data) {
        *static_cast<std::string*>(data) = std::string(module) + "/" + function + ": " + msg;
      },
      sink);
#endif
}

/// The text of a solver's return flag (SUNDIALS allocates it; the caller frees it).
template <typename NameFn>
std::string sundials_flag_name(NameFn name_of, long flag) {
  char* name = name_of(flag);
  std::string s = name ? name : "unknown flag";
  std::free(name);
  return s;
}

}  // namespace detail
}  // namespace flexdyn
