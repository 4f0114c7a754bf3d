// Neighbour search cost per particle on 2D/3D lattices of 10^4 .. 10^6 particles with the
// fluid's support radius 3h, h = 1.2 dx (DESIGN.md §4), i.e. 36 neighbours per particle in 2D.
// Counter ns_per_particle = wall time of one iteration / number of particles.
//
//   bench_neighbour_search --benchmark_min_time=0.2 --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true      (see bench/README.md)
//
// Variants: build (bin sources), self_query (CSR lists), build+self_query (one time step),
// query (targets given explicitly), and the self query on a randomly shuffled particle order
// with and without reordering by CellList::spatial_order (memory locality).
#include "fsi/core/kernel.hpp"
#include "fsi/core/neighbour_search.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace {

using fsi::core::Box;
using fsi::core::CellList;
using fsi::core::Index;
using fsi::core::kDim;
using fsi::core::NeighbourList;
using fsi::core::Vec;

constexpr double kSpacing = 1e-3;                // dx [m]
constexpr double kRadius = 3.0 * 1.2 * kSpacing; // 3h, h = 1.2 dx

struct Scene {
    std::vector<Vec> points;
    Box domain;
};

// Square (cube) lattice of about n points, cell-centred, first axis fastest (the order
// fill_box produces); domain padded by one support.
Scene lattice(Index n) {
    const int side = static_cast<int>(std::lround(std::pow(static_cast<double>(n), 1.0 / kDim)));
    Scene scene;
    long total = 1;
    for (int a = 0; a < kDim; ++a) {
        total *= side;
    }
    scene.points.reserve(static_cast<std::size_t>(total));
    for (long k = 0; k < total; ++k) {
        long r = k;
        Vec x;
        for (int a = 0; a < kDim; ++a) {
            x[a] = (static_cast<double>(r % side) + 0.5) * kSpacing;
            r /= side;
        }
        scene.points.push_back(x);
    }
    scene.domain.lower = Vec::Constant(-kRadius);
    scene.domain.upper = Vec::Constant(side * kSpacing + kRadius);
    return scene;
}

void set_counters(benchmark::State& state, std::size_t particles, std::size_t pairs) {
    // kIsIterationInvariantRate | kInvert: time / (iterations * value) = ns per particle.
    state.counters["ns_per_particle"] = benchmark::Counter(
        static_cast<double>(particles) * 1e-9,
        benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
    state.counters["particles"] = static_cast<double>(particles);
    state.counters["pairs_per_particle"] =
        particles ? static_cast<double>(pairs) / static_cast<double>(particles) : 0.0;
}

void BM_Build(benchmark::State& state) {
    const Scene scene = lattice(static_cast<Index>(state.range(0)));
    CellList cells(scene.domain, kRadius);
    cells.build(scene.points); // warm-up: steady state of a time loop (memory allocated)
    for (auto _ : state) {
        cells.build(scene.points);
        benchmark::ClobberMemory();
    }
    set_counters(state, scene.points.size(), 0);
}

void BM_SelfQuery(benchmark::State& state) {
    const Scene scene = lattice(static_cast<Index>(state.range(0)));
    CellList cells(scene.domain, kRadius);
    cells.build(scene.points);
    NeighbourList list;
    cells.self_query(kRadius, list); // warm-up
    for (auto _ : state) {
        cells.self_query(kRadius, list);
        benchmark::DoNotOptimize(list.indices.data());
    }
    set_counters(state, scene.points.size(), list.pair_count());
}

void BM_BuildAndSelfQuery(benchmark::State& state) {
    const Scene scene = lattice(static_cast<Index>(state.range(0)));
    CellList cells(scene.domain, kRadius);
    NeighbourList list;
    cells.build(scene.points); // warm-up
    cells.self_query(kRadius, list);
    for (auto _ : state) {
        cells.build(scene.points);
        cells.self_query(kRadius, list);
        benchmark::DoNotOptimize(list.indices.data());
    }
    set_counters(state, scene.points.size(), list.pair_count());
}

void BM_Query(benchmark::State& state) {
    const Scene scene = lattice(static_cast<Index>(state.range(0)));
    CellList cells(scene.domain, kRadius);
    cells.build(scene.points);
    NeighbourList list;
    cells.query(scene.points, kRadius, true, list); // warm-up
    for (auto _ : state) {
        cells.query(scene.points, kRadius, true, list);
        benchmark::DoNotOptimize(list.indices.data());
    }
    set_counters(state, scene.points.size(), list.pair_count());
}

// Particles in random memory order (what a long Lagrangian run drifts towards); range(1) = 1
// reorders them once by CellList::spatial_order first, as a solver would every few steps.
void BM_ShuffledBuildAndSelfQuery(benchmark::State& state) {
    Scene scene = lattice(static_cast<Index>(state.range(0)));
    std::mt19937_64 rng(42);
    std::shuffle(scene.points.begin(), scene.points.end(), rng);
    CellList cells(scene.domain, kRadius);
    if (state.range(1) == 1) {
        cells.build(scene.points);
        const auto order = cells.spatial_order();
        std::vector<Vec> sorted(scene.points.size());
        for (std::size_t k = 0; k < order.size(); ++k) {
            sorted[k] = scene.points[order[k]];
        }
        scene.points.swap(sorted);
    }
    NeighbourList list;
    cells.build(scene.points); // warm-up
    cells.self_query(kRadius, list);
    for (auto _ : state) {
        cells.build(scene.points);
        cells.self_query(kRadius, list);
        benchmark::DoNotOptimize(list.indices.data());
    }
    set_counters(state, scene.points.size(), list.pair_count());
}

// Minimum over repetitions (--benchmark_repetitions=N): on a shared machine the fastest run
// is the one least disturbed by other processes.
double minimum(const std::vector<double>& v) {
    return *std::min_element(v.begin(), v.end());
}

// Baseline of a fluid pair loop over the CSR lists: per-particle gather of the kernel sum
// sum_j w(|x_ij|) and the shape tensor sum_j w x_ij (x) x_ij (a density summation plus the
// M of (2-12)); reports pairs per second (the fluid's target is 2e8 on this machine class).
void BM_PairLoopKernelAndShapeTensor(benchmark::State& state) {
    const Scene scene = lattice(static_cast<Index>(state.range(0)));
    CellList cells(scene.domain, kRadius);
    cells.build(scene.points);
    NeighbourList list;
    cells.self_query(kRadius, list);
    const fsi::core::GaussianKernel kernel(1.2 * kSpacing);
    const Index n = static_cast<Index>(scene.points.size());
    std::vector<double> kernel_sum(scene.points.size());
    std::vector<fsi::core::Mat> shape(scene.points.size());
    for (auto _ : state) {
#pragma omp parallel for schedule(static)
        for (Index i = 0; i < n; ++i) {
            const Vec& xi = scene.points[i];
            double sum = 0.0;
            fsi::core::Mat m = fsi::core::Mat::Zero();
            for (Index j : list.of(i)) {
                const Vec xij = scene.points[j] - xi;
                const double w = kernel.value_squared(xij.squaredNorm());
                sum += w;
                m.noalias() += w * xij * xij.transpose();
            }
            kernel_sum[i] = sum;
            shape[i] = m;
        }
        benchmark::DoNotOptimize(kernel_sum.data());
        benchmark::DoNotOptimize(shape.data());
    }
    state.counters["pairs_per_second"] = benchmark::Counter(
        static_cast<double>(list.pair_count()), benchmark::Counter::kIsIterationInvariantRate);
    set_counters(state, scene.points.size(), list.pair_count());
}

void sizes(benchmark::internal::Benchmark* b) {
    b->Arg(10'000)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond)->UseRealTime();
    b->ComputeStatistics("min", minimum);
}

void shuffled_sizes(benchmark::internal::Benchmark* b) {
    for (long sorted : {0, 1}) {
        for (long n : {10'000, 100'000, 1'000'000}) {
            b->Args({n, sorted});
        }
    }
    b->ArgNames({"n", "spatially_sorted"})->Unit(benchmark::kMillisecond)->UseRealTime();
    b->ComputeStatistics("min", minimum);
}

} // namespace

BENCHMARK(BM_Build)->Apply(sizes);
BENCHMARK(BM_SelfQuery)->Apply(sizes);
BENCHMARK(BM_BuildAndSelfQuery)->Apply(sizes);
BENCHMARK(BM_Query)->Apply(sizes);
BENCHMARK(BM_ShuffledBuildAndSelfQuery)->Apply(shuffled_sizes);
BENCHMARK(BM_PairLoopKernelAndShapeTensor)->Apply(sizes);
