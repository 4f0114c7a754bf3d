#pragma once
// The per-point fields an evaluation of the rates reads in its pair loops, for the fluid
// particles [0, nf) and the ghosts [nf, nf + ng) together (a periodic image reads the fields
// of its particle, NeighbourCache::origin).

#include "fsi/core/types.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace fsi::fluid {

using core::Index;
using core::Mat;
using core::Vec;

struct GhostSet;

struct PointFields {
    std::vector<Vec> visc_v;               // velocity in the viscous and artificial-viscosity terms
    std::vector<Vec> cont_v;               // velocity in the continuity equation
    std::vector<double> volume;            // V = m / rho (fluid), V0 (ghost)
    std::vector<double> mass;              // m (fluid), rho_s V0 (ghost, 2-45)
    std::vector<double> p_over_rho2;       // p / rho^2 (pressure_gradient = sph)
    std::vector<Mat> minv;                 // shape tensor inverse M^-1
    std::vector<Mat> sigma_minv;           // sigma M^-1
    std::vector<double> artificial_stress; // R = epsilon max(-p, 0) (sph: R / rho^2)

    // Sized for the fluid and the ghosts: fluid volumes dx^d, ghost volumes their own,
    // M^-1 = I / m0.
    void size(Index fluid_count, const GhostSet& ghosts, double fluid_volume, double m0);
    // Drops the fluid rows flagged (flagged.size() = the fluid count) from every array; the
    // ghost rows after them shift down unchanged.
    void remove_fluid(std::span<const std::uint8_t> flagged);
};

} // namespace fsi::fluid
