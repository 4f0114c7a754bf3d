#pragma once
// The ULPH scheme (paper §2.1, §2.3): the rates of the fluid particles and the fields of the
// ghosts at the current positions, from the nonlocal operators (2-12..2-15) in the current
// configuration.
//
// Pair force on fluid particle I from neighbour J (fluid or ghost), x_IJ = x_J - x_I:
//   f_IJ = V_I V_J w_IJ [ (sigma_I M_I^-1 + sigma_J M_J^-1) x_IJ
//                         + alpha h c0 rho0 pi_IJ 1/2 (M_I^-1 + M_J^-1) x_IJ ]
// which is antisymmetric (f_JI = -f_IJ) and so conserves linear momentum exactly. The
// artificial viscosity (2-26) as printed uses only M_I^-1 and is not antisymmetric; it is
// symmetrised here with 1/2 (M_I^-1 + M_J^-1). m_I dv_I/dt = sum_J f_IJ + m_I g (2-28).
// Variants a case switches on: the Laplacian viscous force (ViscousOperator), the textbook SPH
// pressure gradient in place of the ULPH one (PressureGradient::sph, the reference of the
// tensile-instability test) and the artificial stress of particles in tension.
//
// Ghosts: pressure by (2-42) (with the wall acceleration), density by the exact inverse of the
// Tait EOS, mass rho V0 (2-45). The fluid strain rate near a wall uses the ghost velocity
// v_s = 2 v_wall - v_tilde (no-slip, 2-40/2-41) or v_s = v_tilde (free-slip); the continuity
// equation and the artificial viscosity use the prescribed wall velocity. Ghost stress:
// free-slip sigma_s = -p_s I; no-slip adds the Shepard average of the neighbouring fluid
// viscous stress (the wall shear stress). Ghost shape tensors: GhostShape.
//
// Every sum is a per-point gather over the neighbour list in its fixed order, so the rates
// do not depend on the number of threads. The speed-critical loops are fused here (one pass
// for the shape tensor, the velocity gradient and the divergence; one for the momentum). In
// the common case (no periodic images, one-sided ghosts, SPH pressure or artificial stress)
// each pair force is computed once, from the half list (neighbour_cache.hpp), and both ends
// gather it in their list order.

#include "fsi/core/kernel.hpp"
#include "fsi/core/types.hpp"
#include "fsi/fluid/fluid_parameters.hpp"

#include <vector>

namespace fsi::fluid {

struct FluidParticles;
struct GhostSet;
struct PointFields;
class NeighbourCache;

// What the shape pass computes besides the operators, from the same lists and weights (null:
// not computed): the kernel fill of every fluid particle (free_surface.hpp: kernel_fill) and
// its gradient (particle_shifting.hpp: concentration_gradient), the same sums in the same
// order, so the same bits as those functions.
struct FillOutputs {
    double* fill = nullptr;  // per fluid particle
    Vec* gradient = nullptr; // per fluid particle
};

class UlphScheme {
  public:
    UlphScheme(const FluidParameters& parameters, const core::GaussianKernel& kernel, double m0);

    // drho/dt, dv/dt and the viscous stress of every fluid particle, the ghost fields and the
    // ghost reactions, from the lists of `points`; the fill outputs asked for. Returns the
    // number of shape-tensor fallbacks among the fluid particles.
    Index evaluate(FluidParticles& particles, GhostSet& ghosts, const NeighbourCache& points,
                   PointFields& fields, bool parallel, const FillOutputs& fill = {});

    // The wall ghosts' shape tensors are computed once (rigid walls); a restart restores it.
    bool wall_shape_ready = false;

  private:
    void fluid_fields(const FluidParticles& particles, PointFields& fields, bool parallel) const;
    void ghost_shape_tensors(const GhostSet& ghosts, const NeighbourCache& points,
                             PointFields& fields, Index nf, bool parallel);
    void ghost_fields(const FluidParticles& particles, GhostSet& ghosts,
                      const NeighbourCache& points, PointFields& fields, bool parallel) const;
    template <bool kImages, bool kVelocityGradient, bool kFill, bool kFillGradient>
    Index shape_pass(FluidParticles& particles, const NeighbourCache& points, PointFields& fields,
                     const FillOutputs& fill, bool parallel) const;
    template <bool kImages, bool kVelocityGradient>
    Index shape_pass_with(FluidParticles& particles, const NeighbourCache& points,
                          PointFields& fields, const FillOutputs& fill, bool parallel) const;
    void wall_shear_stress(const FluidParticles& particles, GhostSet& ghosts,
                           const NeighbourCache& points, PointFields& fields, bool parallel) const;
    template <bool kArtificialViscosity, bool kLaplacian>
    void plain_force_passes(FluidParticles& particles, GhostSet& ghosts,
                            const NeighbourCache& points, const PointFields& fields, bool parallel);
    void general_force_passes(FluidParticles& particles, GhostSet& ghosts,
                              const NeighbourCache& points, const PointFields& fields,
                              bool parallel) const;

    FluidParameters params_;
    core::GaussianKernel kernel_;
    double m0_ = 0.0;                         // isotropic lattice value of the shape tensor
    double h_ = 0.0;                          // smoothing length
    double w_dx_ = 0.0;                       // kernel weight at the spacing (artificial stress)
    double artificial_viscosity_scale_ = 0.0; // alpha h c0 rho0
    bool laplacian_viscosity_ = false;
    bool sph_pressure_ = false;
    bool artificial_stress_on_ = false;
    double p_in_stress_ = 1.0;        // the pressure enters sigma M^-1 (ulph) or only the SPH term
    std::vector<Vec> pair_force_;     // scratch: the plain pair force of every listed pair
    std::vector<double> rest_volume_; // scratch: V0 per particle point (fill outputs)
};

// Isotropic shape tensor value m0 = tr(M) / d of a full square (cubic) lattice of spacing dx.
double lattice_shape_value(const core::GaussianKernel& kernel, double dx);

} // namespace fsi::fluid
