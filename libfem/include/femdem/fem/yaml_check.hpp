#pragma once
// Strict YAML for libfem's readers: yaml-cpp keeps every pair of a duplicated key (lookups see
// the first) and ignores documents after the first, so a file that says one thing twice would
// silently mean one of them. These refuse both, naming the file, the line and the key.
#include <string>

namespace femdem::fem {

/// Throws Error `origin:LINE: key 'a.b' given twice (first at line N)` or
/// `origin: N YAML documents, expected one`. Text that is not valid YAML passes: the caller's
/// own parse reports it.
void check_yaml_text(const std::string& text, const std::string& origin);
/// The same for a file (one that cannot be read passes: the caller reports it).
void check_yaml_file(const std::string& path);

}  // namespace femdem::fem
