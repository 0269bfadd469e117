#include "vdwsph/integrators/butcher_tables.hpp"

#include <arkode/arkode_butcher_erk.h>

#include <stdexcept>

namespace vdw {

namespace {

const char *name_of(ARKODE_ERKTableID id) {
  switch (id) {
  case ARKODE_HEUN_EULER_2_1_2:
    return "ARKODE_HEUN_EULER_2_1_2";
  case ARKODE_BOGACKI_SHAMPINE_4_2_3:
    return "ARKODE_BOGACKI_SHAMPINE_4_2_3";
  case ARKODE_ARK324L2SA_ERK_4_2_3:
    return "ARKODE_ARK324L2SA_ERK_4_2_3";
  case ARKODE_ZONNEVELD_5_3_4:
    return "ARKODE_ZONNEVELD_5_3_4";
  case ARKODE_ARK436L2SA_ERK_6_3_4:
    return "ARKODE_ARK436L2SA_ERK_6_3_4";
  case ARKODE_SAYFY_ABURUB_6_3_4:
    return "ARKODE_SAYFY_ABURUB_6_3_4";
  case ARKODE_CASH_KARP_6_4_5:
    return "ARKODE_CASH_KARP_6_4_5";
  case ARKODE_FEHLBERG_6_4_5:
    return "ARKODE_FEHLBERG_6_4_5";
  case ARKODE_DORMAND_PRINCE_7_4_5:
    return "ARKODE_DORMAND_PRINCE_7_4_5";
  case ARKODE_ARK548L2SA_ERK_8_4_5:
    return "ARKODE_ARK548L2SA_ERK_8_4_5";
  case ARKODE_VERNER_8_5_6:
    return "ARKODE_VERNER_8_5_6";
  case ARKODE_FEHLBERG_13_7_8:
    return "ARKODE_FEHLBERG_13_7_8";
  case ARKODE_KNOTH_WOLKE_3_3:
    return "ARKODE_KNOTH_WOLKE_3_3";
  case ARKODE_ARK437L2SA_ERK_7_3_4:
    return "ARKODE_ARK437L2SA_ERK_7_3_4";
  case ARKODE_ARK548L2SAb_ERK_8_4_5:
    return "ARKODE_ARK548L2SAb_ERK_8_4_5";
  default:
    return nullptr;
  }
}

std::vector<ErkTableInfo> load_all() {
  std::vector<ErkTableInfo> out;
  for (int k = ARKODE_MIN_ERK_NUM; k <= ARKODE_MAX_ERK_NUM; ++k) {
    const auto id = static_cast<ARKODE_ERKTableID>(k);
    ARKodeButcherTable b = ARKodeButcherTable_LoadERK(id);
    if (!b)
      continue;
    const int last = b->stages - 1;
    bool row_is_b = true;
    for (int j = 0; j < b->stages; ++j)
      row_is_b = row_is_b && b->A[last][j] == b->b[j];
    out.push_back({name_of(id), b->stages, b->q, b->d ? b->p : 0, b->c[last] == 1.0 && !row_is_b});
    ARKodeButcherTable_Free(b);
  }
  return out;
}

} // namespace

const std::vector<ErkTableInfo> &erk_tables() {
  static const std::vector<ErkTableInfo> tables = load_all();
  return tables;
}

const ErkTableInfo &erk_table(const std::string &name) {
  for (const auto &t : erk_tables())
    if (t.name == name)
      return t;
  std::string allowed;
  for (const auto &t : erk_tables())
    allowed += (allowed.empty() ? "" : ", ") + t.name;
  throw std::invalid_argument("unknown Butcher table '" + name + "'; allowed: " + allowed);
}

} // namespace vdw
