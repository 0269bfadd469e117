#include "vdwsph/neighbors.hpp"

#include "engine/candidate_lists.hpp"
#include "engine/simd.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace vdw {

int CellGrid::cell_of(double w) const { return std::min(nc_ - 1, static_cast<int>(w / cell_)); }

void CellGrid::build(const PeriodicBox &box, std::span<const double> x, std::span<const double> y,
                     double min_cell) {
  if (!(min_cell > 0.0))
    throw std::invalid_argument("CellGrid: cell size must be positive, got " +
                                std::to_string(min_cell));
  box_ = box;
  const std::size_t n = x.size();
  // At most kCellsPerParticle cells per particle: more cells than that are nearly all empty, and
  // a cell count that follows (L / min_cell)^2 would make the grid's memory unbounded (a box of
  // side 1e5 at h0 = 3: 1e9 cells, 12 GB). Larger cells only add candidates the radius test drops.
  constexpr double kCellsPerParticle = 4.0;
  const double cap =
      std::floor(std::sqrt(kCellsPerParticle * static_cast<double>(std::max<std::size_t>(n, 1))));
  nc_ = static_cast<int>(std::max(1.0, std::min(std::floor(box.L / min_cell), cap)));
  cell_ = box.L / nc_;
  const std::size_t ncell = static_cast<std::size_t>(nc_) * static_cast<std::size_t>(nc_);
  start_.assign(ncell + 1, 0);
  cell_index_.resize(n);
  auto &cell_index = cell_index_;
  for (std::size_t i = 0; i < n; ++i) {
    const int c = cell_of(box.wrap(y[i])) * nc_ + cell_of(box.wrap(x[i]));
    cell_index[i] = c;
    ++start_[static_cast<std::size_t>(c) + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c)
    start_[c + 1] += start_[c];
  members_.resize(n);
  fill_.assign(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    members_[static_cast<std::size_t>(fill_[static_cast<std::size_t>(cell_index[i])]++)] =
        static_cast<std::int32_t>(i);
}

void CellGrid::set_radii(std::span<const double> radius) {
  cell_radius_.assign(start_.size() - 1, 0.0);
  max_radius_ = 0.0;
  for (std::size_t i = 0; i < radius.size(); ++i) {
    auto &r = cell_radius_[static_cast<std::size_t>(cell_index_[i])];
    r = std::max(r, radius[i]);
    max_radius_ = std::max(max_radius_, radius[i]);
  }
}

namespace {

void check_radius(const PeriodicBox &box, std::span<const double> radius) {
  for (std::size_t i = 0; i < radius.size(); ++i)
    if (!(radius[i] > 0.0) || radius[i] > box.max_cutoff())
      throw std::runtime_error("neighbor search: support radius " + std::to_string(radius[i]) +
                               " of particle " + std::to_string(i) + " is outside (0, L/2]");
}

// Rows are built in parallel, each thread into its own buffer for a contiguous block of rows,
// then concatenated in row order: the list is identical for any number of threads.
template <class Candidates>
void build_rows(const PeriodicBox &box, std::span<const double> x, std::span<const double> y,
                std::span<const double> radius, NeighborList &out, Candidates &&candidates) {
  check_radius(box, radius);
  const std::size_t n = x.size();
  out.offsets.assign(n + 1, 0);
  auto &buffers = out.per_thread;
  int threads = 1;
#ifdef _OPENMP
  threads = omp_get_max_threads();
#endif
  buffers.resize(static_cast<std::size_t>(threads));
  std::vector<std::size_t> first_row(static_cast<std::size_t>(threads) + 1);
#pragma omp parallel num_threads(threads)
  {
    int t = 0;
#ifdef _OPENMP
    t = omp_get_thread_num();
#endif
    const auto ut = static_cast<std::size_t>(t);
    const std::size_t lo = n * ut / static_cast<std::size_t>(threads);
    const std::size_t hi = n * (ut + 1) / static_cast<std::size_t>(threads);
    auto &b = buffers[ut];
    b.j.clear();
    b.dx.clear();
    b.dy.clear();
    b.r.clear();
    for (std::size_t i = lo; i < hi; ++i) {
      candidates(i, [&](std::int32_t j) {
        const auto uj = static_cast<std::size_t>(j);
        const double dx = box.min_image_near(x[i] - x[uj]);
        const double dy = box.min_image_near(y[i] - y[uj]);
        const double r2 = dx * dx + dy * dy;
        const double cut = 0.5 * (radius[i] + radius[uj]);
        if (r2 < cut * cut) {
          b.j.push_back(j);
          b.dx.push_back(dx);
          b.dy.push_back(dy);
          b.r.push_back(std::sqrt(r2));
        }
      });
      out.offsets[i + 1] = static_cast<std::int64_t>(b.j.size()); // local count, fixed below
    }
    first_row[ut] = lo;
    if (t == threads - 1)
      first_row[ut + 1] = n;
  }
  std::size_t total = 0;
  for (std::size_t t = 0; t < buffers.size() && t < static_cast<std::size_t>(threads); ++t) {
    for (std::size_t i = first_row[t]; i < first_row[t + 1]; ++i)
      out.offsets[i + 1] += static_cast<std::int64_t>(total);
    total += buffers[t].j.size();
  }
  out.j.resize(total);
  out.dx.resize(total);
  out.dy.resize(total);
  out.r.resize(total);
  std::size_t at = 0;
  for (std::size_t t = 0; t < static_cast<std::size_t>(threads); ++t) {
    const auto &b = buffers[t];
    std::copy(b.j.begin(), b.j.end(), out.j.begin() + static_cast<std::ptrdiff_t>(at));
    std::copy(b.dx.begin(), b.dx.end(), out.dx.begin() + static_cast<std::ptrdiff_t>(at));
    std::copy(b.dy.begin(), b.dy.end(), out.dy.begin() + static_cast<std::ptrdiff_t>(at));
    std::copy(b.r.begin(), b.r.end(), out.r.begin() + static_cast<std::ptrdiff_t>(at));
    at += b.j.size();
  }
}

// The entries appended to the list's and the inner list's buffers.
struct Appended {
  std::size_t all = 0, inner = 0;
};

// Writes the entries (partner b << 32 | a, for the row of b) of the first `lanes` candidates
// (members) that pass r2 < cut2 to `out` and those that pass r2 < cut_in2 also to `out_inner`,
// each in lane order; returns their counts.
// Every lane's writes happen and the counts advance by the tests: no branch per candidate, and
// the inner list needs no flag to be tested later.
VDWSPH_INLINE inline Appended append_partners(std::uint64_t *out, std::uint64_t *out_inner,
                                              const std::int32_t *members, std::size_t lanes,
                                              const Lanes &r2, const Lanes &cut2,
                                              const Lanes &cut_in2, std::uint64_t a) {
#if defined(__AVX512F__)
  static_assert(lane_count == 8);
  const auto lt = [](const Lanes &p, const Lanes &q) {
    return _mm512_cmp_pd_mask(static_cast<__m512d>(p), static_cast<__m512d>(q), _CMP_LT_OQ);
  };
  const auto real = static_cast<__mmask8>((1u << lanes) - 1u);
  const __mmask8 hit = real & lt(r2, cut2), in = hit & lt(r2, cut_in2);
  // (The zero-masked forms: the plain ones use _mm512_undefined_epi32, which GCC 12 reports as
  // maybe-uninitialized.)
  const __m512i ids = _mm512_maskz_cvtepi32_epi64(
      0xFF, _mm256_loadu_si256(reinterpret_cast<const __m256i *>(members)));
  const __m512i e = _mm512_or_epi64(_mm512_maskz_slli_epi64(0xFF, ids, 32),
                                    _mm512_set1_epi64(static_cast<long long>(a)));
  _mm512_mask_compressstoreu_epi64(out, hit, e); // the hits, packed in lane order
  _mm512_mask_compressstoreu_epi64(out_inner, in, e);
  return {static_cast<std::size_t>(__builtin_popcount(hit)),
          static_cast<std::size_t>(__builtin_popcount(in))};
#else
  const LaneMask hit = r2 < cut2, in = r2 < cut_in2;
  Appended used;
  for (std::size_t l = 0; l < lanes; ++l) {
    const std::uint64_t e = static_cast<std::uint64_t>(members[l]) << 32 | a;
    const bool h = hit[l];
    out[used.all] = e;
    out_inner[used.inner] = e;
    used.all += h;
    used.inner += h & static_cast<bool>(in[l]);
  }
  return used;
#endif
}

// The number of entries for each row b.
void count_rows(std::span<const std::uint64_t> entries, std::vector<std::int64_t> &count) {
  for (const std::uint64_t e : entries)
    ++count[e >> 32];
}
// Each entry's partner a into its row b at the row's next position (at[b]++), in entry order.
void scatter_rows(std::span<const std::uint64_t> entries, std::vector<std::int64_t> &at,
                  std::vector<std::int32_t> &out_j) {
  for (const std::uint64_t e : entries)
    out_j[static_cast<std::size_t>(at[e >> 32]++)] = static_cast<std::int32_t>(e & 0xFFFFFFFFu);
}

} // namespace

void build_candidate_lists(const PeriodicBox &box, const CellGrid &grid, std::span<const double> x,
                           std::span<const double> y, std::span<const double> radius,
                           std::span<const double> inner_radius,
                           std::span<const std::int32_t> visit, CandidateList &out,
                           CandidateList &inner, CandidateScratch &scratch) {
  check_radius(box, radius);
  const std::size_t n = x.size();
  for (std::size_t i = 0; i < n; ++i)
    if (!(inner_radius[i] <= radius[i]))
      throw std::invalid_argument(
          "build_candidate_lists: inner radius " + std::to_string(inner_radius[i]) +
          " of particle " + std::to_string(i) + " exceeds its radius " + std::to_string(radius[i]));
  int threads = 1;
#ifdef _OPENMP
  threads = omp_get_max_threads();
#endif
  const auto nt = static_cast<std::size_t>(threads);
  scratch.found.resize(nt);
  scratch.found_inner.resize(nt);
  scratch.position.resize(nt);
  scratch.position_inner.resize(nt);
  out.offsets.resize(n + 1);
  inner.offsets.resize(n + 1);
  // Candidates in cell order, a lane group at a time; the padding is never a partner (lane >=
  // count), and the tests are the scalar ones lane by lane, so the list is the same.
  const auto members = grid.members();
  for (auto *v : {&scratch.x, &scratch.y, &scratch.radius, &scratch.inner_radius})
    v->resize(n + lane_count, 0.0);
  scratch.members.resize(n + lane_count, 0);
  const auto sn = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::ptrdiff_t sk = 0; sk < sn; ++sk) {
    const auto k = static_cast<std::size_t>(sk);
    const auto m = static_cast<std::size_t>(members[k]);
    scratch.members[k] = members[k];
    scratch.x[k] = x[m], scratch.y[k] = y[m];
    scratch.radius[k] = radius[m], scratch.inner_radius[k] = inner_radius[m];
  }
  const std::int32_t *cell_members = scratch.members.data();
  const double *cx = scratch.x.data(), *cy = scratch.y.data();
  const double *cr = scratch.radius.data(), *c_inner = scratch.inner_radius.data();
#pragma omp parallel num_threads(threads)
  {
    std::size_t t = 0;
#ifdef _OPENMP
    t = static_cast<std::size_t>(omp_get_thread_num());
#endif
    auto &found = scratch.found[t];
    auto &found_inner = scratch.found_inner[t];
    auto &count = scratch.position[t];
    auto &count_inner = scratch.position_inner[t];
    // The buffers only grow (their sizes are the most entries a build has had; `used` counts
    // this build's), so a rebuild neither allocates nor clears them.
    for (auto *f : {&found, &found_inner})
      if (f->size() < 4 * lane_count)
        f->resize(4 * lane_count);
    Appended used;
    count.assign(n, 0);
    count_inner.assign(n, 0);
    // Sweep: block t of the visiting order; each a goes to the rows of its partners b.
    for (std::size_t s = n * t / nt; s < n * (t + 1) / nt; ++s) {
      const auto a = static_cast<std::size_t>(visit[s]);
      const Lanes xa(x[a]), ya(y[a]), ra(radius[a]), ia(inner_radius[a]);
      grid.for_each_candidate_cell(
          x[a], y[a], radius[a], [&](std::int32_t begin, std::int32_t end) {
            for (std::int32_t k = begin; k < end; k += static_cast<std::int32_t>(lane_count)) {
              const auto uk = static_cast<std::size_t>(k);
              // The same operands as from b's side (min_image_near is odd, + commutes): symmetric.
              const Lanes dx = min_image_near(box, xa - Lanes(cx + uk, stdx::element_aligned));
              const Lanes dy = min_image_near(box, ya - Lanes(cy + uk, stdx::element_aligned));
              const Lanes r2 = dx * dx + dy * dy;
              const Lanes cut = 0.5 * (ra + Lanes(cr + uk, stdx::element_aligned));
              const Lanes cut_in = 0.5 * (ia + Lanes(c_inner + uk, stdx::element_aligned));
              const std::size_t lanes =
                  std::min<std::size_t>(lane_count, static_cast<std::size_t>(end - k));
              if (used.all + lane_count > found.size())
                found.resize(2 * found.size());
              if (used.inner + lane_count > found_inner.size())
                found_inner.resize(2 * found_inner.size());
              const Appended now =
                  append_partners(found.data() + used.all, found_inner.data() + used.inner,
                                  cell_members + uk, lanes, r2, cut * cut, cut_in * cut_in, a);
              used.all += now.all;
              used.inner += now.inner;
            }
          });
    }
    const std::span<const std::uint64_t> entries(found.data(), used.all);
    const std::span<const std::uint64_t> entries_inner(found_inner.data(), used.inner);
    count_rows(entries, count);
    count_rows(entries_inner, count_inner);
#pragma omp barrier
    // Row offsets, then each block's first position in each row (blocks in order).
#pragma omp single
    {
      out.offsets[0] = inner.offsets[0] = 0;
      for (std::size_t b = 0; b < n; ++b) {
        std::int64_t at = out.offsets[b], at_inner = inner.offsets[b];
        for (std::size_t u = 0; u < nt; ++u) {
          const std::int64_t c = scratch.position[u][b], ci = scratch.position_inner[u][b];
          scratch.position[u][b] = at;
          scratch.position_inner[u][b] = at_inner;
          at += c;
          at_inner += ci;
        }
        out.offsets[b + 1] = at;
        inner.offsets[b + 1] = at_inner;
      }
      // Headroom, so that a rebuild with a few more pairs than the last does not allocate.
      for (auto [list, size] : {std::pair{&out, out.offsets[n]}, {&inner, inner.offsets[n]}}) {
        const auto want = static_cast<std::size_t>(size);
        if (list->j.capacity() < want)
          list->j.reserve(want + want / 4);
        list->j.resize(want);
      }
    } // implicit barrier
    scatter_rows(entries, count, out.j);
    scatter_rows(entries_inner, count_inner, inner.j);
  }
}

void build_neighbor_list(const PeriodicBox &box, const CellGrid &grid, std::span<const double> x,
                         std::span<const double> y, std::span<const double> radius,
                         NeighborList &out) {
  build_rows(box, x, y, radius, out, [&](std::size_t i, auto &&visit) {
    grid.for_each_candidate(x[i], y[i], radius[i], visit);
  });
}

void build_neighbor_list_brute_force(const PeriodicBox &box, std::span<const double> x,
                                     std::span<const double> y, std::span<const double> radius,
                                     NeighborList &out) {
  const auto n = static_cast<std::int32_t>(x.size());
  build_rows(box, x, y, radius, out, [&](std::size_t, auto &&visit) {
    for (std::int32_t j = 0; j < n; ++j)
      visit(j);
  });
}

} // namespace vdw
