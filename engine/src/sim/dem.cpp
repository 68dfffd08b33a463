#include "icedrill/engine/dem.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <istream>
#include <numeric>
#include <ostream>

#include "icedrill/core/error.h"
#include "icedrill/engine/contact_law.h"

namespace icedrill::engine {

namespace {

inline bool nonzero3(const double* s) {
  return s[0] != 0.0 || s[1] != 0.0 || s[2] != 0.0;
}
inline bool nonzero5(const double* s) {
  return s[0] != 0.0 || s[1] != 0.0 || s[2] != 0.0 || s[3] != 0.0 || s[4] != 0.0;
}

// Interleaves the low 21 bits of three integers (Morton / Z-order key).
std::uint64_t spread3(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

template <class T>
void write_vec(std::ostream& o, const std::vector<T>& v) {
  const std::uint64_t n = v.size();
  o.write(reinterpret_cast<const char*>(&n), sizeof n);
  o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}
template <class T>
void read_vec(std::istream& in, std::vector<T>& v) {
  std::uint64_t n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  if (!in || n > (1ull << 34)) throw core::InputError("checkpoint is truncated or corrupt");
  v.resize(n);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!in) throw core::InputError("checkpoint is truncated");
}
template <class T>
void write_pod(std::ostream& o, const T& v) {
  o.write(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T>
void read_pod(std::istream& in, T& v) {
  in.read(reinterpret_cast<char*>(&v), sizeof v);
  if (!in) throw core::InputError("checkpoint is truncated");
}

struct Carry {
  std::int32_t a, b;
  std::int64_t k;  // old entry
  bool flip;       // a/b swapped relative to the old entry (ξ changes sign)
};

}  // namespace

Dem::Dem(Particles particles, const Material& soil, const Material& drill_material,
         DampingModel damping, DemSettings settings, ContainerSettings container,
         DrillSettings drill)
    : p_(std::move(particles)),
      soil_(soil),
      drill_mat_(drill_material),
      s_(settings),
      c_(container),
      d_(std::move(drill)) {
  pp_ = mix(soil_, soil_, soil_.friction, soil_.rolling_friction, soil_.restitution, damping);
  pd_ = mix(soil_, drill_mat_, drill_mat_.friction, drill_mat_.rolling_friction,
            drill_mat_.restitution, damping);
  s_.threads = std::max(1, s_.threads);
  const std::size_t n = p_.size();
  wall_shear_.assign(3 * n, 0.0);
  floor_shear_.assign(3 * n, 0.0);
  wall_adt_.assign(n, 0.0);
  floor_adt_.assign(n, 0.0);
  mesh_tri_.assign(kMeshSlots * n, -1);
  mesh_shear_.assign(3 * kMeshSlots * n, 0.0);
  mesh_heat_.assign(6 * kMeshSlots * n, 0.0);
  init_grid();
  build_lists();
  compute_forces();
}

void Dem::init_grid() {
  if (d_.enabled && !d_.mesh.triangles.empty()) {
    double rmax = 0.0;
    for (double r : p_.radius) rmax = std::max(rmax, r);
    grid_ = MeshGrid(d_.mesh, std::max(2.0 * rmax, 0.001), rmax * 1.0001);
  }
}

DrillState Dem::drill_state() const {
  return d_.motion.at(time());
}

DrillView Dem::drill_view() const {
  const DrillState st = drill_state();
  DrillView v;
  v.axis_x = d_.axis_x;
  v.axis_y = d_.axis_y;
  v.tip_z = st.tip_z;
  v.angle = st.angle;
  v.omega = st.omega;
  v.feed_speed = st.feed_speed;
  v.elements = d_.elements;
  v.element_length = d_.element_length;
  v.outer_radius = d_.outer_radius;
  v.shaft_radius = d_.shaft_radius;
  return v;
}

void Dem::set_frozen(std::span<const std::uint8_t> frozen) {
  for (std::size_t i = 0; i < p_.size(); ++i) {
    p_.frozen[i] = frozen[i];
    if (frozen[i]) {
      p_.vx[i] = p_.vy[i] = p_.vz[i] = 0.0;
      p_.wx[i] = p_.wy[i] = p_.wz[i] = 0.0;
    }
  }
  build_lists();
  compute_forces();
}

void Dem::reset_at_rest() {
  for (auto* v : {&p_.vx, &p_.vy, &p_.vz, &p_.wx, &p_.wy, &p_.wz})
    std::fill(v->begin(), v->end(), 0.0);
  for (auto* v : {&nb_shear_, &wall_shear_, &floor_shear_, &mesh_shear_})
    std::fill(v->begin(), v->end(), 0.0);
  std::fill(mesh_tri_.begin(), mesh_tri_.end(), -1);
  build_lists();
  compute_forces();
}

bool Dem::needs_rebuild() const {
  const double lim2 = 0.25 * s_.skin * s_.skin;
  const std::size_t n = p_.size();
  const double *x = p_.x.data(), *y = p_.y.data(), *z = p_.z.data();
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = x[i] - x0_[i], dy = y[i] - y0_[i], dz = z[i] - z0_[i];
    if (dx * dx + dy * dy + dz * dz > lim2) return true;
  }
  return false;
}

void Dem::reorder() {
  const std::size_t n = p_.size();
  if (n < 2) return;
  double lo[3] = {1e300, 1e300, 1e300}, rmax = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    lo[0] = std::min(lo[0], p_.x[i]);
    lo[1] = std::min(lo[1], p_.y[i]);
    lo[2] = std::min(lo[2], p_.z[i]);
    rmax = std::max(rmax, p_.radius[i]);
  }
  const double inv = 1.0 / std::max(2.0 * rmax, 1e-9);
  std::vector<std::uint64_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto cx = static_cast<std::uint64_t>((p_.x[i] - lo[0]) * inv);
    const auto cy = static_cast<std::uint64_t>((p_.y[i] - lo[1]) * inv);
    const auto cz = static_cast<std::uint64_t>((p_.z[i] - lo[2]) * inv);
    key[i] = spread3(cx) | spread3(cy) << 1 | spread3(cz) << 2;
  }
  std::vector<std::int32_t> new_to_old(n), old_to_new(n);
  std::iota(new_to_old.begin(), new_to_old.end(), 0);
  std::stable_sort(new_to_old.begin(), new_to_old.end(),
                   [&](std::int32_t a, std::int32_t b) { return key[a] < key[b]; });
  for (std::size_t k = 0; k < n; ++k)
    old_to_new[static_cast<std::size_t>(new_to_old[k])] = static_cast<std::int32_t>(k);
  p_.permute(new_to_old);
  auto perm = [&](auto& v, std::size_t w) {
    auto tmp = v;
    for (std::size_t k = 0; k < n; ++k)
      for (std::size_t q = 0; q < w; ++q)
        tmp[k * w + q] = v[static_cast<std::size_t>(new_to_old[k]) * w + q];
    v.swap(tmp);
  };
  perm(wall_shear_, 3);
  perm(floor_shear_, 3);
  perm(wall_adt_, 1);
  perm(floor_adt_, 1);
  perm(mesh_tri_, kMeshSlots);
  perm(mesh_shear_, 3 * kMeshSlots);
  perm(mesh_heat_, 6 * kMeshSlots);
  for (PairExchange& e : spilled_) {
    e.i = old_to_new[static_cast<std::size_t>(e.i)];
    e.j = old_to_new[static_cast<std::size_t>(e.j)];
  }
  // Re-map the list's history to the new indices, then rebuild.
  std::vector<Carry> carry;
  for (std::size_t i = 0; i < n; ++i)
    for (std::int32_t k = nb_start_[i]; k < nb_start_[i + 1]; ++k) {
      if (!nonzero3(&nb_shear_[3 * std::size_t(k)]) &&
          (!s_.accumulate_heat || !nonzero5(&nb_heat_[5 * std::size_t(k)])))
        continue;
      std::int32_t a = old_to_new[i], b = old_to_new[static_cast<std::size_t>(nb_j_[k])];
      const bool flip = a > b;
      if (flip) std::swap(a, b);
      carry.push_back({a, b, k, flip});
    }
  std::sort(carry.begin(), carry.end(),
            [](const Carry& u, const Carry& v) { return u.a != v.a ? u.a < v.a : u.b < v.b; });
  // build_lists with an explicit carry: emulate by temporarily swapping in carried data.
  std::vector<double> old_shear = std::move(nb_shear_), old_heat = std::move(nb_heat_);
  nb_shear_.clear();
  nb_heat_.clear();
  nb_start_.assign(n + 1, 0);
  nb_j_.clear();
  // Build a temporary list holding only the carried entries, sorted, so that
  // build_lists() transfers them as if they had always been in this order.
  std::vector<std::int32_t> cnt(n + 1, 0);
  for (const Carry& c : carry) ++cnt[static_cast<std::size_t>(c.a) + 1];
  for (std::size_t i = 0; i < n; ++i) nb_start_[i + 1] = nb_start_[i] + cnt[i + 1];
  nb_j_.resize(carry.size());
  nb_shear_.resize(3 * carry.size());
  nb_heat_.resize(s_.accumulate_heat ? 5 * carry.size() : 0);
  for (std::size_t q = 0; q < carry.size(); ++q) {
    const Carry& c = carry[q];
    nb_j_[q] = c.b;
    const double sg = c.flip ? -1.0 : 1.0;
    for (int d = 0; d < 3; ++d) nb_shear_[3 * q + d] = sg * old_shear[3 * std::size_t(c.k) + d];
    if (s_.accumulate_heat)
      for (int d = 0; d < 5; ++d) nb_heat_[5 * q + d] = old_heat[5 * std::size_t(c.k) + d];
  }
  build_lists();
  if (on_permute_) on_permute_(new_to_old);
}

void Dem::build_lists() {
  const std::size_t n = p_.size();
  ++rebuilds_;
  x0_ = p_.x;
  y0_ = p_.y;
  z0_ = p_.z;
  std::vector<std::int32_t> start(n + 1, 0), nbj;
  if (n > 0) {
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300}, rmax = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      lo[0] = std::min(lo[0], p_.x[i]);
      hi[0] = std::max(hi[0], p_.x[i]);
      lo[1] = std::min(lo[1], p_.y[i]);
      hi[1] = std::max(hi[1], p_.y[i]);
      lo[2] = std::min(lo[2], p_.z[i]);
      hi[2] = std::max(hi[2], p_.z[i]);
      rmax = std::max(rmax, p_.radius[i]);
    }
    const double cell = 2.0 * rmax + s_.skin;
    const double inv = 1.0 / cell;
    int nc[3];
    for (int d = 0; d < 3; ++d) nc[d] = std::max(1, std::min(4096, int((hi[d] - lo[d]) * inv) + 1));
    const std::size_t ncell = std::size_t(nc[0]) * nc[1] * nc[2];
    std::vector<std::int32_t> cell_of(n), cstart(ncell + 1, 0), items(n);
    auto cidx = [&](double v, int d) { return std::min(nc[d] - 1, int((v - lo[d]) * inv)); };
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t c =
          (std::size_t(cidx(p_.z[i], 2)) * nc[1] + cidx(p_.y[i], 1)) * nc[0] + cidx(p_.x[i], 0);
      cell_of[i] = static_cast<std::int32_t>(c);
      ++cstart[c + 1];
    }
    for (std::size_t c = 0; c < ncell; ++c) cstart[c + 1] += cstart[c];
    {
      std::vector<std::int32_t> fill(cstart.begin(), cstart.end() - 1);
      for (std::size_t i = 0; i < n; ++i)
        items[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of[i])]++)] =
            static_cast<std::int32_t>(i);
    }
    // Per-thread lists over contiguous ranges of i, joined in order (deterministic).
    const int T = s_.threads;
    std::vector<std::vector<std::int32_t>> part(T);
    std::vector<std::int32_t> count(n, 0);
#pragma omp parallel num_threads(T)
    {
      const int t = omp_get_thread_num();
      const std::size_t i0 = n * t / T, i1 = n * (t + 1) / T;
      auto& out = part[t];
      out.reserve((i1 - i0) * 8);
      std::vector<std::int32_t> tmp;
      for (std::size_t i = i0; i < i1; ++i) {
        tmp.clear();
        const double xi = p_.x[i], yi = p_.y[i], zi = p_.z[i], ri = p_.radius[i] + s_.skin;
        const bool fi = p_.frozen[i];
        const int cx = cidx(xi, 0), cy = cidx(yi, 1), cz = cidx(zi, 2);
        for (int dz = -1; dz <= 1; ++dz) {
          const int z = cz + dz;
          if (z < 0 || z >= nc[2]) continue;
          for (int dy = -1; dy <= 1; ++dy) {
            const int y = cy + dy;
            if (y < 0 || y >= nc[1]) continue;
            for (int dx = -1; dx <= 1; ++dx) {
              const int x = cx + dx;
              if (x < 0 || x >= nc[0]) continue;
              const std::size_t c = (std::size_t(z) * nc[1] + y) * nc[0] + x;
              for (std::int32_t q = cstart[c]; q < cstart[c + 1]; ++q) {
                const std::int32_t j = items[static_cast<std::size_t>(q)];
                if (static_cast<std::size_t>(j) <= i) continue;
                if (fi && p_.frozen[static_cast<std::size_t>(j)]) continue;
                const double ddx = xi - p_.x[j], ddy = yi - p_.y[j], ddz = zi - p_.z[j];
                const double cut = ri + p_.radius[j];
                if (ddx * ddx + ddy * ddy + ddz * ddz < cut * cut) tmp.push_back(j);
              }
            }
          }
        }
        std::sort(tmp.begin(), tmp.end());
        count[i] = static_cast<std::int32_t>(tmp.size());
        out.insert(out.end(), tmp.begin(), tmp.end());
      }
    }
    for (std::size_t i = 0; i < n; ++i) start[i + 1] = start[i] + count[i];
    nbj.reserve(static_cast<std::size_t>(start[n]));
    for (auto& v : part) nbj.insert(nbj.end(), v.begin(), v.end());
  }
  // Carry history (and heat sums) from the old list; entries that are gone spill their heat.
  const std::size_t m = nbj.size();
  std::vector<double> shear(3 * m, 0.0), heat(s_.accumulate_heat ? 5 * m : 0, 0.0);
  if (!nb_start_.empty() && nb_start_.size() == n + 1) {
    for (std::size_t i = 0; i < n; ++i) {
      std::int32_t ko = nb_start_[i], kn = start[i];
      const std::int32_t eo = nb_start_[i + 1], en = start[i + 1];
      while (ko < eo) {
        const std::size_t uo = static_cast<std::size_t>(ko);
        const bool has_heat = s_.accumulate_heat && nonzero5(&nb_heat_[5 * uo]);
        if (!has_heat && !nonzero3(&nb_shear_[3 * uo])) {
          ++ko;
          continue;
        }
        while (kn < en && nbj[static_cast<std::size_t>(kn)] < nb_j_[uo]) ++kn;
        if (kn < en && nbj[static_cast<std::size_t>(kn)] == nb_j_[uo]) {
          const std::size_t un = static_cast<std::size_t>(kn);
          for (int d = 0; d < 3; ++d) shear[3 * un + d] = nb_shear_[3 * uo + d];
          if (s_.accumulate_heat)
            for (int d = 0; d < 5; ++d) heat[5 * un + d] = nb_heat_[5 * uo + d];
        } else if (has_heat) {
          const double* h = &nb_heat_[5 * uo];
          spilled_.push_back({static_cast<std::int32_t>(i), nb_j_[uo], h[0],
                              h[1] + h[2] + h[3] + h[4], h[1], h[2], h[3], h[4]});
        }
        ++ko;
      }
    }
  }
  nb_start_ = std::move(start);
  nb_j_ = std::move(nbj);
  nb_shear_ = std::move(shear);
  nb_heat_ = std::move(heat);
  const std::size_t T = static_cast<std::size_t>(s_.threads);
  if (T > 1) tbuf_.assign((T - 1) * 6 * n, 0.0);
  tsum_.assign(T, StepTotals{});
}

template <bool kHeat>
void Dem::pair_forces() {
  const std::size_t n = p_.size();
  const int T = s_.threads;
  const double dt = s_.dt;
  const double *x = p_.x.data(), *y = p_.y.data(), *z = p_.z.data();
  const double *vx = p_.vx.data(), *vy = p_.vy.data(), *vz = p_.vz.data();
  const double *wx = p_.wx.data(), *wy = p_.wy.data(), *wz = p_.wz.data();
  const double *rad = p_.radius.data(), *mass = p_.mass.data();
  const std::int32_t* start = nb_start_.data();
  const std::int32_t* nbj = nb_j_.data();
  double* shear = nb_shear_.data();
  double* heat = kHeat ? nb_heat_.data() : nullptr;
  const PairConstants pc = pp_;
  const std::int64_t total = start[n];
#pragma omp parallel num_threads(T)
  {
    const int t = omp_get_thread_num();
    double *fx, *fy, *fz, *tx, *ty, *tz;
    if (t == 0) {
      fx = p_.fx.data();
      fy = p_.fy.data();
      fz = p_.fz.data();
      tx = p_.tx.data();
      ty = p_.ty.data();
      tz = p_.tz.data();
    } else {
      double* b = tbuf_.data() + std::size_t(t - 1) * 6 * n;
      std::fill(b, b + 6 * n, 0.0);
      fx = b;
      fy = b + n;
      fz = b + 2 * n;
      tx = b + 3 * n;
      ty = b + 4 * n;
      tz = b + 5 * n;
    }
    // Split by list entries so that threads get equal work; the split depends only on the
    // list, so a fixed thread count always sums in the same order.
    const std::int64_t e0 = total * t / T, e1 = total * (t + 1) / T;
    const std::size_t i0 =
        static_cast<std::size_t>(std::upper_bound(start, start + n + 1, e0) - start - 1);
    const std::size_t i1 =
        t == T - 1
            ? n
            : static_cast<std::size_t>(std::upper_bound(start, start + n + 1, e1) - start - 1);
    std::int64_t contacts = 0;
    double dissipated = 0.0;
    ContactForce cf;
    for (std::size_t i = i0; i < i1; ++i) {
      const std::int32_t kb = start[i], ke = start[i + 1];
      if (kb == ke) continue;
      const double xi = x[i], yi = y[i], zi = z[i], ri = rad[i], mi = mass[i];
      const double vxi = vx[i], vyi = vy[i], vzi = vz[i];
      const double wxi = wx[i], wyi = wy[i], wzi = wz[i];
      double fxi = 0, fyi = 0, fzi = 0, txi = 0, tyi = 0, tzi = 0;
      for (std::int32_t k = kb; k < ke; ++k) {
        const std::size_t j = static_cast<std::size_t>(nbj[k]);
        const double dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
        const double rs = ri + rad[j];
        const double r2 = dx * dx + dy * dy + dz * dz;
        double* sh = shear + 3 * std::size_t(k);
        if (r2 >= rs * rs) {
          if (sh[0] != 0.0 || sh[1] != 0.0 || sh[2] != 0.0) sh[0] = sh[1] = sh[2] = 0.0;
          continue;
        }
        const double dist = std::sqrt(r2);
        const double inv = 1.0 / dist;
        const double nx = dx * inv, ny = dy * inv, nz = dz * inv;
        const double rj = rad[j], mj = mass[j];
        const double r_eff = ri * rj / rs, m_eff = mi * mj / (mi + mj);
        const double cwx = ri * wxi + rj * wx[j], cwy = ri * wyi + rj * wy[j],
                     cwz = ri * wzi + rj * wz[j];
        const double vrx = vxi - vx[j] - (cwy * nz - cwz * ny);
        const double vry = vyi - vy[j] - (cwz * nx - cwx * nz);
        const double vrz = vzi - vz[j] - (cwx * ny - cwy * nx);
        hertz_mindlin<kHeat>(pc, nx, ny, nz, rs - dist, r_eff, m_eff, vrx, vry, vrz, wxi - wx[j],
                             wyi - wy[j], wzi - wz[j], dt, sh, cf);
        fxi += cf.fx;
        fyi += cf.fy;
        fzi += cf.fz;
        fx[j] -= cf.fx;
        fy[j] -= cf.fy;
        fz[j] -= cf.fz;
        txi += -ri * cf.cx + cf.mx;
        tyi += -ri * cf.cy + cf.my;
        tzi += -ri * cf.cz + cf.mz;
        tx[j] += -rj * cf.cx - cf.mx;
        ty[j] += -rj * cf.cy - cf.my;
        tz[j] += -rj * cf.cz - cf.mz;
        ++contacts;
        if constexpr (kHeat) {
          double* h = heat + 5 * std::size_t(k);
          h[0] += cf.a * dt;
          h[1] += cf.power.sliding * dt;
          h[2] += cf.power.normal_damping * dt;
          h[3] += cf.power.tangential_damping * dt;
          h[4] += cf.power.rolling * dt;
          dissipated += cf.power.sliding + cf.power.normal_damping + cf.power.tangential_damping +
                        cf.power.rolling;
        }
      }
      fx[i] += fxi;
      fy[i] += fyi;
      fz[i] += fzi;
      tx[i] += txi;
      ty[i] += tyi;
      tz[i] += tzi;
    }
    tsum_[static_cast<std::size_t>(t)].pair_contacts = contacts;
    tsum_[static_cast<std::size_t>(t)].dissipated_power = dissipated;
#pragma omp barrier
    if (T > 1) {
      // Fixed-order reduction of the per-thread buffers into thread 0's arrays.
      const std::size_t q0 = n * t / T, q1 = n * (t + 1) / T;
      double* dst[6] = {p_.fx.data(), p_.fy.data(), p_.fz.data(),
                        p_.tx.data(), p_.ty.data(), p_.tz.data()};
      for (int u = 1; u < T; ++u) {
        const double* b = tbuf_.data() + std::size_t(u - 1) * 6 * n;
        for (int c = 0; c < 6; ++c) {
          double* dd = dst[c];
          const double* src = b + std::size_t(c) * n;
          for (std::size_t q = q0; q < q1; ++q) dd[q] += src[q];
        }
      }
    }
  }
}

template <bool kHeat>
void Dem::body_forces() {
  const std::size_t n = p_.size();
  const int T = s_.threads;
  const double dt = s_.dt;
  const DrillState ds = d_.motion.at(static_cast<double>(step_ + 1) * dt);
  // Rotation is clockwise seen from above: ω about −z. Body frame → world: Rz(−angle).
  const double ca = std::cos(ds.angle), sa = std::sin(ds.angle);
  const double om = ds.omega, feed = ds.feed_speed;
  const bool drill_on = d_.enabled && !d_.mesh.triangles.empty();
  const double ax = d_.axis_x, ay = d_.axis_y;
  const PairConstants pd = pd_;
#pragma omp parallel num_threads(T)
  {
    const int t = omp_get_thread_num();
    StepTotals loc;
    ContactForce cf;
    struct Hit {
      std::int32_t tri;
      Vec3 q;
      double d;
      Feature f;
    };
    Hit hits[16];
    const std::size_t i0 = n * t / T, i1 = n * (t + 1) / T;
    for (std::size_t i = i0; i < i1; ++i) {
      if (p_.frozen[i]) continue;
      const double xi = p_.x[i], yi = p_.y[i], zi = p_.z[i], ri = p_.radius[i];
      const double mi = p_.mass[i];
      const double wxi = p_.wx[i], wyi = p_.wy[i], wzi = p_.wz[i];
      double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0;
      // Static wall contact with normal n (wall → particle) and overlap delta.
      auto wall = [&](double nx, double ny, double nz, double delta, double* sh) {
        const double vrx = p_.vx[i] - ri * (wyi * nz - wzi * ny);
        const double vry = p_.vy[i] - ri * (wzi * nx - wxi * nz);
        const double vrz = p_.vz[i] - ri * (wxi * ny - wyi * nx);
        hertz_mindlin<kHeat>(pd, nx, ny, nz, delta, ri, mi, vrx, vry, vrz, wxi, wyi, wzi, dt, sh,
                             cf);
        fx += cf.fx;
        fy += cf.fy;
        fz += cf.fz;
        tx += -ri * cf.cx + cf.mx;
        ty += -ri * cf.cy + cf.my;
        tz += -ri * cf.cz + cf.mz;
        ++loc.wall_contacts;
        if constexpr (kHeat)
          loc.dissipated_power += cf.power.sliding + cf.power.normal_damping +
                                  cf.power.tangential_damping + cf.power.rolling;
      };
      if (c_.cylinder) {
        double* sh = &wall_shear_[3 * i];
        const double rin = c_.radius - ri;
        const double rxy2 = xi * xi + yi * yi;
        const double rxy = rxy2 > rin * rin ? std::sqrt(rxy2) : 0.0;
        const double delta = ri - (c_.radius - rxy);
        if (rxy > 0.0 && delta > 0.0) {
          wall(-xi / rxy, -yi / rxy, 0.0, delta, sh);
          if constexpr (kHeat) wall_adt_[i] += cf.a * dt;
        } else if (nonzero3(sh)) {
          sh[0] = sh[1] = sh[2] = 0.0;
        }
      }
      if (c_.floor) {
        double* sh = &floor_shear_[3 * i];
        const double delta = ri - (zi - c_.floor_z);
        if (delta > 0.0) {
          wall(0.0, 0.0, 1.0, delta, sh);
          if constexpr (kHeat) floor_adt_[i] += cf.a * dt;
        } else if (nonzero3(sh)) {
          sh[0] = sh[1] = sh[2] = 0.0;
        }
      }
      std::int32_t* slot = &mesh_tri_[kMeshSlots * i];
      int nh = 0;
      if (drill_on) {
        const double px = xi - ax, py = yi - ay;
        const double lz = zi - ds.tip_z;
        if (lz > -ri && lz < d_.length + ri &&
            px * px + py * py < (d_.outer_radius + ri) * (d_.outer_radius + ri)) {
          // World → body: rotate by +angle about z (the body turned by −angle).
          const Vec3 pl{ca * px - sa * py, sa * px + ca * py, lz};
          std::int32_t cnt = 0;
          const std::int32_t* cand = grid_.candidates(pl, cnt);
          // Faces first, then edges and vertices that are not part of an accepted face
          // (a sphere over a face also "touches" the neighbours' shared edge) and not the
          // same point as an accepted contact (an edge shared by two triangles).
          for (int pass = 0; pass < 2; ++pass)
            for (std::int32_t c = 0; c < cnt; ++c) {
              const Triangle& tr = d_.mesh.triangles[static_cast<std::size_t>(cand[c])];
              const ClosestPoint cp = closest_point(tr, pl);
              if ((cp.feature == Feature::kFace) != (pass == 0)) continue;
              const Vec3 dv = pl - cp.point;
              const double d2 = dot(dv, dv);
              if (d2 >= ri * ri || d2 == 0.0) continue;
              bool dup = false;
              const double eps = 1e-6 * ri;
              for (int h = 0; h < nh && !dup; ++h) {
                if (norm(hits[h].q - cp.point) < eps) dup = true;
                if (pass == 1 && hits[h].f == Feature::kFace) {
                  const Triangle& ta = d_.mesh.triangles[static_cast<std::size_t>(hits[h].tri)];
                  if (norm(closest_point(ta, cp.point).point - cp.point) < eps) dup = true;
                }
              }
              if (dup || nh >= kMeshSlots) continue;
              hits[nh++] = {cand[c], cp.point, std::sqrt(d2), cp.feature};
            }
        }
      }
      // Free the slots whose contact has ended. Their heat sums stay in the slot (same
      // particle) and are handed over at the next thermal step.
      for (int s = 0; s < kMeshSlots; ++s) {
        if (slot[s] < 0) continue;
        bool live = false;
        for (int h = 0; h < nh; ++h) live |= hits[h].tri == slot[s];
        if (live) continue;
        slot[s] = -1;
        double* sh = &mesh_shear_[3 * (kMeshSlots * i + s)];
        sh[0] = sh[1] = sh[2] = 0.0;
      }
      for (int h = 0; h < nh; ++h) {
        int s = -1;
        for (int q = 0; q < kMeshSlots; ++q)
          if (slot[q] == hits[h].tri) s = q;
        if (s < 0)
          for (int q = 0; q < kMeshSlots && s < 0; ++q)
            if (slot[q] < 0) s = q;
        if (s < 0) continue;
        slot[s] = hits[h].tri;
        const std::size_t us = kMeshSlots * i + static_cast<std::size_t>(s);
        // Body-frame normal and contact point back to the world frame.
        const Vec3 dl = (1.0 / hits[h].d) * (Vec3{ca * (xi - ax) - sa * (yi - ay),
                                                  sa * (xi - ax) + ca * (yi - ay), zi - ds.tip_z} -
                                             hits[h].q);
        const double nx = ca * dl.x + sa * dl.y, ny = -sa * dl.x + ca * dl.y, nz = dl.z;
        const double qx = ca * hits[h].q.x + sa * hits[h].q.y + ax;
        const double qy = -sa * hits[h].q.x + ca * hits[h].q.y + ay;
        // Drill surface velocity at q: ω = (0, 0, −om), feed along −z.
        const double vdx = om * (qy - ay), vdy = -om * (qx - ax), vdz = -feed;
        const double vrx = p_.vx[i] - ri * (wyi * nz - wzi * ny) - vdx;
        const double vry = p_.vy[i] - ri * (wzi * nx - wxi * nz) - vdy;
        const double vrz = p_.vz[i] - ri * (wxi * ny - wyi * nx) - vdz;
        hertz_mindlin<kHeat>(pd, nx, ny, nz, ri - hits[h].d, ri, mi, vrx, vry, vrz, wxi, wyi,
                             wzi + om, dt, &mesh_shear_[3 * us], cf);
        fx += cf.fx;
        fy += cf.fy;
        fz += cf.fz;
        tx += -ri * cf.cx + cf.mx;
        ty += -ri * cf.cy + cf.my;
        tz += -ri * cf.cz + cf.mz;
        loc.drill_force_z -= cf.fz;
        // Torque of the particle force about the axis, along −z (the rotation sense).
        loc.drill_torque -= (qx - ax) * cf.fy - (qy - ay) * cf.fx;
        loc.drill_power += cf.fx * vdx + cf.fy * vdy + cf.fz * vdz;
        ++loc.drill_contacts;
        if constexpr (kHeat) {
          double* hh = &mesh_heat_[6 * us];
          hh[0] += cf.a * dt;
          hh[1] += cf.power.sliding * dt;
          hh[2] += cf.power.normal_damping * dt;
          hh[3] += cf.power.tangential_damping * dt;
          hh[4] += cf.power.rolling * dt;
          hh[5] =
              std::clamp(std::floor(hits[h].q.z / d_.element_length), 0.0, double(d_.elements - 1));
          loc.dissipated_power += cf.power.sliding + cf.power.normal_damping +
                                  cf.power.tangential_damping + cf.power.rolling;
        }
      }
      p_.fx[i] += fx;
      p_.fy[i] += fy;
      p_.fz[i] += fz;
      p_.tx[i] += tx;
      p_.ty[i] += ty;
      p_.tz[i] += tz;
    }
    StepTotals& ts = tsum_[static_cast<std::size_t>(t)];
    ts.drill_force_z = loc.drill_force_z;
    ts.drill_torque = loc.drill_torque;
    ts.drill_power = loc.drill_power;
    ts.drill_contacts = loc.drill_contacts;
    ts.wall_contacts = loc.wall_contacts;
    ts.dissipated_power += loc.dissipated_power;
  }
}

void Dem::compute_forces() {
  std::fill(p_.fx.begin(), p_.fx.end(), 0.0);
  std::fill(p_.fy.begin(), p_.fy.end(), 0.0);
  std::fill(p_.fz.begin(), p_.fz.end(), 0.0);
  std::fill(p_.tx.begin(), p_.tx.end(), 0.0);
  std::fill(p_.ty.begin(), p_.ty.end(), 0.0);
  std::fill(p_.tz.begin(), p_.tz.end(), 0.0);
  if (s_.accumulate_heat) {
    pair_forces<true>();
    body_forces<true>();
  } else {
    pair_forces<false>();
    body_forces<false>();
  }
  StepTotals tot;
  for (const StepTotals& ts : tsum_) {  // thread order: deterministic
    tot.drill_force_z += ts.drill_force_z;
    tot.drill_torque += ts.drill_torque;
    tot.drill_power += ts.drill_power;
    tot.pair_contacts += ts.pair_contacts;
    tot.drill_contacts += ts.drill_contacts;
    tot.wall_contacts += ts.wall_contacts;
    tot.dissipated_power += ts.dissipated_power;
  }
  totals_ = tot;
}

void Dem::step() {
  const std::size_t n = p_.size();
  const double dt = s_.dt, h = 0.5 * dt, g = s_.gravity;
  {
    double *x = p_.x.data(), *y = p_.y.data(), *z = p_.z.data();
    double *vx = p_.vx.data(), *vy = p_.vy.data(), *vz = p_.vz.data();
    double *wx = p_.wx.data(), *wy = p_.wy.data(), *wz = p_.wz.data();
    const double *fx = p_.fx.data(), *fy = p_.fy.data(), *fz = p_.fz.data();
    const double *tx = p_.tx.data(), *ty = p_.ty.data(), *tz = p_.tz.data();
    const double *im = p_.inv_mass.data(), *ii = p_.inv_inertia.data();
    const std::uint8_t* fr = p_.frozen.data();
#pragma omp parallel for num_threads(s_.threads) schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      if (fr[i]) continue;
      vx[i] += h * fx[i] * im[i];
      vy[i] += h * fy[i] * im[i];
      vz[i] += h * (fz[i] * im[i] - g);
      wx[i] += h * tx[i] * ii[i];
      wy[i] += h * ty[i] * ii[i];
      wz[i] += h * tz[i] * ii[i];
      x[i] += dt * vx[i];
      y[i] += dt * vy[i];
      z[i] += dt * vz[i];
    }
  }
  if (needs_rebuild()) {
    if (s_.reorder_every > 0 && (rebuilds_ % s_.reorder_every) == 0)
      reorder();
    else
      build_lists();
  }
  compute_forces();
  {
    double *vx = p_.vx.data(), *vy = p_.vy.data(), *vz = p_.vz.data();
    double *wx = p_.wx.data(), *wy = p_.wy.data(), *wz = p_.wz.data();
    const double *fx = p_.fx.data(), *fy = p_.fy.data(), *fz = p_.fz.data();
    const double *tx = p_.tx.data(), *ty = p_.ty.data(), *tz = p_.tz.data();
    const double *im = p_.inv_mass.data(), *ii = p_.inv_inertia.data();
    const std::uint8_t* fr = p_.frozen.data();
#pragma omp parallel for num_threads(s_.threads) schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      if (fr[i]) continue;
      vx[i] += h * fx[i] * im[i];
      vy[i] += h * fy[i] * im[i];
      vz[i] += h * (fz[i] * im[i] - g);
      wx[i] += h * tx[i] * ii[i];
      wy[i] += h * ty[i] * ii[i];
      wz[i] += h * tz[i] * ii[i];
    }
  }
  ++step_;
  work_ += totals_.drill_power * dt;
  if (s_.accumulate_heat) {
    const DrillState ds = drill_state();
    drive_work_ += totals_.drill_power * dt;
    torque_omega_ += totals_.drill_torque * ds.omega * dt;
    omega_sum_ += ds.omega * dt;
    ++heat_steps_;
  }
}

void Dem::take_thermal(ThermalStepInput& out) {
  const double dt = s_.dt;
  const double span = static_cast<double>(heat_steps_) * dt;
  out.dt = span;
  out.t0 = time() - span;
  out.pairs.clear();
  out.drill.clear();
  out.walls.clear();
  out.pairs.insert(out.pairs.end(), spilled_.begin(), spilled_.end());
  spilled_.clear();
  const std::size_t n = p_.size();
  if (s_.accumulate_heat) {
    for (std::size_t i = 0; i < n; ++i)
      for (std::int32_t k = nb_start_[i]; k < nb_start_[i + 1]; ++k) {
        double* h = &nb_heat_[5 * std::size_t(k)];
        if (!nonzero5(h)) continue;
        out.pairs.push_back({static_cast<std::int32_t>(i), nb_j_[k], h[0],
                             h[1] + h[2] + h[3] + h[4], h[1], h[2], h[3], h[4]});
        std::fill(h, h + 5, 0.0);
      }
    for (std::size_t u = 0; u < kMeshSlots * n; ++u) {
      double* h = &mesh_heat_[6 * u];
      if (!nonzero5(h)) continue;
      out.drill.push_back({static_cast<std::int32_t>(u / kMeshSlots),
                           static_cast<std::int32_t>(h[5]), h[0], h[1] + h[2] + h[3] + h[4], h[1],
                           h[2], h[3], h[4]});
      std::fill(h, h + 6, 0.0);
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (wall_adt_[i] != 0.0) out.walls.push_back({static_cast<std::int32_t>(i), 0, wall_adt_[i]});
      if (floor_adt_[i] != 0.0)
        out.walls.push_back({static_cast<std::int32_t>(i), 1, floor_adt_[i]});
      wall_adt_[i] = floor_adt_[i] = 0.0;
    }
  }
  out.drive_work = drive_work_;
  out.torque_omega_mean = span > 0 ? torque_omega_ / span : 0.0;
  out.mean_omega = span > 0 ? omega_sum_ / span : 0.0;
  drive_work_ = torque_omega_ = omega_sum_ = 0.0;
  heat_steps_ = 0;
}

void Dem::save(std::ostream& o) const {
  const std::uint64_t magic = 0x69636564726c6331ULL;  // "icedrlc1"
  write_pod(o, magic);
  write_pod(o, step_);
  write_pod(o, rebuilds_);
  write_pod(o, work_);
  write_pod(o, s_.threads);
  for (const auto* v :
       {&p_.x,           &p_.y,         &p_.z,      &p_.vx,      &p_.vy,       &p_.vz,
        &p_.wx,          &p_.wy,        &p_.wz,     &p_.fx,      &p_.fy,       &p_.fz,
        &p_.tx,          &p_.ty,        &p_.tz,     &p_.radius,  &p_.mass,     &p_.inv_mass,
        &p_.inv_inertia, &nb_shear_,    &nb_heat_,  &x0_,        &y0_,         &z0_,
        &wall_shear_,    &floor_shear_, &wall_adt_, &floor_adt_, &mesh_shear_, &mesh_heat_})
    write_vec(o, *v);
  write_vec(o, p_.material);
  write_vec(o, p_.id);
  write_vec(o, p_.frozen);
  write_vec(o, nb_start_);
  write_vec(o, nb_j_);
  write_vec(o, mesh_tri_);
  write_pod(o, totals_);
}

void Dem::load(std::istream& in) {
  std::uint64_t magic = 0;
  read_pod(in, magic);
  if (magic != 0x69636564726c6331ULL)
    throw core::InputError("not an icedrill checkpoint (bad magic number)");
  read_pod(in, step_);
  read_pod(in, rebuilds_);
  read_pod(in, work_);
  int threads = 0;
  read_pod(in, threads);
  for (auto* v :
       {&p_.x,           &p_.y,         &p_.z,      &p_.vx,      &p_.vy,       &p_.vz,
        &p_.wx,          &p_.wy,        &p_.wz,     &p_.fx,      &p_.fy,       &p_.fz,
        &p_.tx,          &p_.ty,        &p_.tz,     &p_.radius,  &p_.mass,     &p_.inv_mass,
        &p_.inv_inertia, &nb_shear_,    &nb_heat_,  &x0_,        &y0_,         &z0_,
        &wall_shear_,    &floor_shear_, &wall_adt_, &floor_adt_, &mesh_shear_, &mesh_heat_})
    read_vec(in, *v);
  read_vec(in, p_.material);
  read_vec(in, p_.id);
  read_vec(in, p_.frozen);
  read_vec(in, nb_start_);
  read_vec(in, nb_j_);
  read_vec(in, mesh_tri_);
  read_pod(in, totals_);
  // A state saved without heat (a settled bed) carries no per-entry heat sums; a Dem that
  // accumulates them needs one zeroed slot per list entry (heat side, issue 5).
  if (s_.accumulate_heat && nb_heat_.size() != 5 * nb_j_.size())
    nb_heat_.assign(5 * nb_j_.size(), 0.0);
  if (!s_.accumulate_heat) nb_heat_.clear();
  init_grid();
  const std::size_t T = static_cast<std::size_t>(s_.threads);
  if (T > 1) tbuf_.assign((T - 1) * 6 * p_.size(), 0.0);
  tsum_.assign(T, StepTotals{});
}

}  // namespace icedrill::engine
