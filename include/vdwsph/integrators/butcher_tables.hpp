// The explicit Butcher tables that SUNDIALS 6.4 ships (ARKODE_ERKTableID), by their SUNDIALS
// names, with stage count, order and embedding order as ARKODE reports them.
#pragma once

#include <string>
#include <vector>

namespace vdw {

struct ErkTableInfo {
  std::string name; // e.g. "ARKODE_DORMAND_PRINCE_7_4_5"
  int stages = 0;
  int order = 0;           // q
  int embedding_order = 0; // p; 0 when the table has no embedding (fixed step only)
  // Last node c_s = 1 while the last row of A differs from b. SUNDIALS 6.4's ERKStep then takes
  // the last stage's f as f(y_n+1) (it tests c_s = 1 instead of a_s = b, SUNDIALS issue #311),
  // which lowers the order; ErkIntegrator works around it (sundials_integrators.cpp).
  bool last_stage_not_fsal = false;
};

// All 15, in ARKODE's numbering.
const std::vector<ErkTableInfo> &erk_tables();

// Throws std::invalid_argument listing the allowed names.
const ErkTableInfo &erk_table(const std::string &name);

} // namespace vdw
