// evtol_vehicle_gen SPEC.yaml [--out DIR]: writes DIR/vehicle.yaml and DIR/meshes/.
#include <cstdio>
#include <exception>
#include <string>

#include "evtol/core/error.hpp"
#include "vehicle_gen.hpp"

int main(int argc, char** argv) {
  std::string spec, out;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::puts("usage: evtol_vehicle_gen SPEC.yaml [--out DIR]\n"
                "Generates a vehicle folder (vehicle.yaml + meshes/) from a parametric spec.\n"
                "DIR defaults to the spec's output_dir (relative to the spec). See docs/vehicles.md.");
      return 0;
    }
    if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (spec.empty() && !a.empty() && a[0] != '-') {
      spec = a;
    } else {
      std::fprintf(stderr, "evtol_vehicle_gen: unexpected argument '%s' (try --help)\n", a.c_str());
      return 2;
    }
  }
  if (spec.empty()) {
    std::fprintf(stderr, "evtol_vehicle_gen: missing SPEC.yaml (try --help)\n");
    return 2;
  }
  try {
    const auto dir = out.empty() ? evtol::vehicle_gen::default_output_dir(spec) : std::filesystem::path(out);
    const auto s = evtol::vehicle_gen::generate(spec, dir);
    std::printf("%s\nwrote %s\n", s.text.c_str(), s.vehicle_yaml.string().c_str());
    return 0;
  } catch (const evtol::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "evtol_vehicle_gen: %s\n", e.what());
    return 1;
  }
}
