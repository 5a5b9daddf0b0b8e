#pragma once
// Which implementation of the contact loop (the ~80 % of a DEM step) runs in this process.
//
// Both give the same bits (docs/dem.md, "Contact kernels"; tested): the choice is about speed
// only, never about results. `automatic` (the default) takes the AVX-512 kernel on a CPU that
// has it and the scalar one elsewhere; the environment variable FEMDEM_DEM_KERNEL
// (= scalar | avx512 | automatic) sets the starting choice, e.g. to time one against the other.
#include <string>

namespace femdem::dem {

enum class ContactKernel { automatic, scalar, avx512 };

// Throws DemError for avx512 on a CPU (or build) without it.
void set_contact_kernel(ContactKernel kernel);
// The kernel that runs now: scalar or avx512, never automatic.
ContactKernel active_contact_kernel();
bool avx512_contact_kernel_available();

std::string to_string(ContactKernel kernel);
// "automatic" | "scalar" | "avx512"; throws DemError naming `where` and the accepted values.
ContactKernel contact_kernel_from_string(const std::string& name, const std::string& where);

}  // namespace femdem::dem
