#include "fsi/solid/solid_probes.hpp"

#include <algorithm>

namespace fsi::solid {

std::vector<std::string> probe_columns(const std::vector<SolidProbe>& probes) {
    std::vector<std::string> columns;
    for (const SolidProbe& p : probes) {
        auto add = [&](std::initializer_list<const char*> quantities) {
            for (const char* q : quantities) {
                columns.push_back(p.name + "." + q);
            }
        };
        switch (p.type) {
        case SolidProbe::Type::point:
            add({"ux", "uy", "vx", "vy"});
            break;
        case SolidProbe::Type::reaction:
            add({"fx", "fy"});
            break;
        case SolidProbe::Type::energy:
            add({"strain", "kinetic", "total", "external_work", "dissipated", "stabilisation"});
            break;
        case SolidProbe::Type::damage:
            add({"mean", "max", "broken_bonds", "released"});
            break;
        case SolidProbe::Type::hourglass:
            add({"indicator"});
            break;
        case SolidProbe::Type::residual:
            add({"relative", "force", "damping"});
            break;
        }
    }
    return columns;
}

void sample_probes(const std::vector<SolidProbe>& probes, const SolidModel& model,
                   std::vector<double>& values) {
    values.clear();
    std::vector<double> damage;
    for (const SolidProbe& p : probes) {
        switch (p.type) {
        case SolidProbe::Type::point: {
            const Vec u = model.displacements()[p.particle];
            const Vec v = model.velocities()[p.particle];
            values.insert(values.end(), {u[0], u[1], v[0], v[1]});
            break;
        }
        case SolidProbe::Type::reaction: {
            const Vec r = model.reaction(p.particles);
            values.insert(values.end(), {r[0], r[1]});
            break;
        }
        case SolidProbe::Type::energy: {
            const SolidEnergies e = model.energies();
            values.insert(values.end(), {e.strain, e.kinetic, e.strain + e.kinetic, e.external_work,
                                         e.dissipated, e.stabilisation});
            break;
        }
        case SolidProbe::Type::damage: {
            damage.resize(model.size());
            model.damage(damage);
            double sum = 0.0, max = 0.0;
            for (double phi : damage) {
                sum += phi;
                max = std::max(max, phi);
            }
            values.insert(values.end(), {sum / static_cast<double>(damage.size()), max,
                                         static_cast<double>(model.broken_bond_count()),
                                         static_cast<double>(model.released_count())});
            break;
        }
        case SolidProbe::Type::hourglass:
            values.push_back(model.hourglass_indicator());
            break;
        case SolidProbe::Type::residual:
            values.insert(values.end(), {model.relative_residual(), model.out_of_balance_force(),
                                         model.damping_coefficient()});
            break;
        }
    }
}

} // namespace fsi::solid
