#pragma once
// The golden tables: each recomputed from the code, compared with data/<name>.golden.
#include "golden_file.hpp"

namespace femdem::golden {

Table contact_law_table();
Table rev_homogenized_table();

}  // namespace femdem::golden
