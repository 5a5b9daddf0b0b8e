#pragma once
// REV state files (HDF5). Layout, format "femdem-rev" version 1, documented in docs/formats.md:
// group /rev with attributes and one dataset per array of RevState. Writes go to a temporary
// name, are flushed and renamed, so an existing file is never left half-written.
#include <string>

#include "femdem/dem/rev_state.hpp"

namespace femdem::dem {

constexpr int kRevFormatVersion = 1;

// Save `state`; `config_yaml` (may be empty) is stored with it for provenance.
void save_rev(const std::string& path, const RevState& state, const std::string& config_yaml = "");
// Load; throws DemError naming the file and the missing or malformed item.
RevState load_rev(const std::string& path, std::string* config_yaml = nullptr);

// The same layout under an open HDF5 location (file or group id), for tools that store many
// REV states in one file (the coupling's Gauss-point states).
void write_rev_state(long long location_id, const RevState& state);
RevState read_rev_state(long long location_id, const std::string& where);

}  // namespace femdem::dem
