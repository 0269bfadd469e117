#include "vdwsph/analysis/report.hpp"

#include "vdwsph/analysis/drop_analysis.hpp"
#include "vdwsph/analysis/plots.hpp"
#include "vdwsph/case.hpp"
#include "vdwsph/io/atomic_file.hpp"
#include "vdwsph/io/h5part.hpp"

#include <ostream>

namespace vdw {

namespace fs = std::filesystem;

namespace {

// The equation of state is taken from the case echoed into the snapshot, so that a snapshot is
// analyzed with the constants it was run with.
VanDerWaals eos_of(const Snapshot &s) {
  VanDerWaals eos;
  auto get = [&](const char *key, double &v) {
    auto it = s.case_echo.find(key);
    if (it != s.case_echo.end())
      v = std::stod(it->second);
  };
  get("fluid.kB", eos.kB);
  get("fluid.alpha", eos.alpha);
  get("fluid.beta", eos.beta);
  return eos;
}

// The kernel likewise (echoed as a TOML string; absent before kernel.type existed: Lucy's).
KernelType kernel_of(const Snapshot &s) {
  auto it = s.case_echo.find("kernel.type");
  return it != s.case_echo.end() && it->second.find("wendland-c2") != std::string::npos
             ? KernelType::wendland_c2
             : KernelType::lucy;
}

} // namespace

nlohmann::json analyze_path(const fs::path &target, const ReportOptions &options,
                            std::ostream *log) {
  fs::path file = target;
  if (fs::is_directory(target)) {
    const auto snaps = io::list_snapshots(target);
    if (snaps.empty())
      throw CaseError("'" + target.string() + "' holds no snapshot (snap_*.h5part)");
    file = snaps.back();
  } else if (!fs::exists(target)) {
    throw CaseError("'" + target.string() + "': no such file or folder");
  }
  const Snapshot snap = io::read_h5part(file);
  const Thermodynamics thermo(eos_of(snap));
  const DropAnalysis a = analyze_drop(snap, thermo);
  // A bare file name has an empty parent: its folder is the current one.
  fs::path out = options.out_dir.empty() ? file.parent_path() : options.out_dir;
  if (out.empty())
    out = ".";
  fs::create_directories(out);
  nlohmann::json j = to_json(a);
  j["snapshot"] = file.string();
  io::write_text_atomically(out / "analysis.json", j.dump(2) + "\n");
  write_profiles_csv(out / "profiles.csv", a);
  if (options.plots) {
    if (!gnuplot_available()) {
      if (log)
        *log << "warning: gnuplot not found on PATH; no PNG plots written\n";
    } else {
      plot_particles(snap, out);
      plot_density_field(snap, out, "density_field", 200, kernel_of(snap));
      plot_profiles(a, out);
      plot_phase_diagram(a, thermo, out);
    }
  }
  if (log)
    *log << format_report(a);
  return j;
}

} // namespace vdw
