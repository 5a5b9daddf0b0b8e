// The process-wide choice of contact loop (contact_kernel.hpp).
#include "femdem/dem/contact_kernel.hpp"

#include <atomic>
#include <cstdlib>

#include "contact_loop.hpp"
#include "femdem/dem/error.hpp"

namespace femdem::dem {

namespace {

ContactKernel resolve(ContactKernel kernel) {
  if (kernel == ContactKernel::automatic)
    return detail::avx512_contact_loop_available() ? ContactKernel::avx512 : ContactKernel::scalar;
  if (kernel == ContactKernel::avx512 && !detail::avx512_contact_loop_available())
    throw DemError(
        "contact kernel avx512: this CPU (or this build) has no AVX-512F; use scalar or automatic");
  return kernel;
}

ContactKernel initial_kernel() {
  const char* name = std::getenv("FEMDEM_DEM_KERNEL");
  if (name == nullptr || *name == '\0') return resolve(ContactKernel::automatic);
  return resolve(contact_kernel_from_string(name, "environment variable FEMDEM_DEM_KERNEL"));
}

std::atomic<ContactKernel>& current() {
  static std::atomic<ContactKernel> kernel{initial_kernel()};
  return kernel;
}

}  // namespace

void set_contact_kernel(ContactKernel kernel) {
  current().store(resolve(kernel));
}

ContactKernel active_contact_kernel() {
  return current().load(std::memory_order_relaxed);
}

bool avx512_contact_kernel_available() {
  return detail::avx512_contact_loop_available();
}

std::string to_string(ContactKernel kernel) {
  switch (kernel) {
    case ContactKernel::automatic:
      return "automatic";
    case ContactKernel::scalar:
      return "scalar";
    case ContactKernel::avx512:
      return "avx512";
  }
  return "?";
}

ContactKernel contact_kernel_from_string(const std::string& name, const std::string& where) {
  if (name == "automatic") return ContactKernel::automatic;
  if (name == "scalar") return ContactKernel::scalar;
  if (name == "avx512") return ContactKernel::avx512;
  throw DemError(where + ": unknown contact kernel '" + name +
                 "' (expected automatic, scalar or avx512)");
}

}  // namespace femdem::dem
