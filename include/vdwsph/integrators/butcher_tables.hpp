// The explicit Butcher tables that SUNDIALS 6.4 ships (ARKODE_ERKTableID), by their SUNDIALS
// names, with stage count, order and embedding order as ARKODE reports them.
#pragma once

#include <string>
#include <vector>

namespace vdw {

struct ErkTableInfo {
  std::string name; // e.g. "ARKODE_DORMAND_PRINCE_7_4_5"
  int stages = 0;
  int order = 0;            // q
  int embedding_order = 0;  // p; 0 when the table has no embedding (fixed step only)
};

// All 15, in ARKODE's numbering.
const std::vector<ErkTableInfo>& erk_tables();

// Throws std::invalid_argument listing the allowed names.
const ErkTableInfo& erk_table(const std::string& name);

} // namespace vdw
