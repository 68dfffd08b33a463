#include "icedrill/engine/liggghts_export.h"

#include <cstdio>
#include <filesystem>
#include <numbers>
#include <sstream>

#include "icedrill/core/atomic_file.h"
#include "icedrill/core/error.h"
#include "icedrill/engine/bed.h"
#include "icedrill/engine/simulation.h"

namespace icedrill::engine {

LiggghtsExport export_liggghts(const Scenario& sc, const std::string& dir, int threads) {
  core::make_output_folder(dir);
  const PreparedBed bed = prepare_bed(sc, threads, false);
  const Dem dem = make_dem(sc, bed.state, 1, DrillSettings{}, false);
  const Particles& p = dem.particles();
  const double R = sc.bed.bucket_radius, margin = 0.004;
  double zmax = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) zmax = std::max(zmax, p.z[i] + p.radius[i]);
  std::ostringstream d;
  d.precision(17);
  d << "LIGGGHTS data file written by icedrill (settled bed of " << sc.source << ")\n\n"
    << p.size() << " atoms\n1 atom types\n\n"
    << -R - margin << ' ' << R + margin << " xlo xhi\n"
    << -R - margin << ' ' << R + margin << " ylo yhi\n"
    << -margin << ' ' << std::max(zmax, bed.top_z + sc.drill.auger.length) + 0.05
    << " zlo zhi\n\nAtoms\n\n";
  for (std::size_t i = 0; i < p.size(); ++i)
    d << i + 1 << " 1 " << 2.0 * p.radius[i] << ' ' << sc.soil.density << ' ' << p.x[i] << ' '
      << p.y[i] << ' ' << p.z[i] << '\n';
  core::write_file_atomic(std::filesystem::path(dir) / "bed.data", d.str());

  DrillSettings drill = drill_settings(sc, bed.top_z);
  TriangleMesh world;
  const double tip0 = bed.top_z + sc.drill.start_gap;
  for (const Triangle& t : drill.mesh.triangles)
    world.add(t.a + Vec3{drill.axis_x, drill.axis_y, tip0},
              t.b + Vec3{drill.axis_x, drill.axis_y, tip0},
              t.c + Vec3{drill.axis_x, drill.axis_y, tip0});
  core::write_file_atomic(std::filesystem::path(dir) / "auger.stl", to_ascii_stl(world, "auger"));

  if (sc.soil.friction != sc.drill_material.friction ||
      sc.soil.restitution != sc.drill_material.restitution ||
      sc.soil.rolling_friction != sc.drill_material.rolling_friction ||
      sc.soil.shear_modulus != sc.drill_material.shear_modulus ||
      sc.soil.poisson != sc.drill_material.poisson)
    throw core::InputError(
        "the LIGGGHTS export uses one material type for particles, walls and "
        "drill, but materials.drill differs from materials.soil",
        sc.source, "give the drill the soil's mechanical values for the comparison");
  const MotionPhase& ph = sc.phases.front();
  std::ostringstream v;
  v.precision(17);
  v << "# constants of " << sc.source << " for LIGGGHTS (written by icedrill)\n"
    << "variable dt equal " << sc.dt() << "\n"
    << "variable skin equal " << sc.solver.skin << "\n"
    << "variable E equal " << sc.soil.youngs() << "\n"
    << "variable nu equal " << sc.soil.poisson << "\n"
    << "variable e equal " << sc.soil.restitution << "\n"
    << "variable mu equal " << sc.soil.friction << "\n"
    << "variable mur equal " << sc.soil.rolling_friction << "\n"
    << "variable g equal " << sc.solver.gravity << "\n"
    << "variable R equal " << R << "\n"
    << "variable tip0 equal " << tip0 << "\n"
    << "variable period equal " << (ph.omega > 0 ? 2 * std::numbers::pi / ph.omega : 1e30) << "\n"
    << "variable feed equal " << ph.feed_speed << "\n"
    << "variable natoms equal " << p.size() << "\n";
  core::write_file_atomic(std::filesystem::path(dir) / "case.vars", v.str());
  return {p.size(), bed.top_z};
}

}  // namespace icedrill::engine
