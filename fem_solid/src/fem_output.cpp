#include "fsi/fem/fem_output.hpp"

#include "fsi/core/error.hpp"

#include <deal.II/base/data_out_base.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/data_postprocessor.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace fsi::fem {

namespace {

// Cauchy stress from the displacement gradient: the full tensor (for ParaView's tensor
// filters) and its named components.
class StressPostprocessor : public dealii::DataPostprocessor<dim> {
  public:
    explicit StressPostprocessor(const Material& material) : material_(material) {}

    void evaluate_vector_field(const dealii::DataPostprocessorInputs::Vector<dim>& inputs,
                               std::vector<dealii::Vector<double>>& computed) const override {
        for (std::size_t q = 0; q < inputs.solution_gradients.size(); ++q) {
            dealii::Tensor<2, dim> H;
            for (int c = 0; c < dim; ++c) {
                H[c] = inputs.solution_gradients[q][c];
            }
            const dealii::SymmetricTensor<2, dim> sigma =
                cauchy_stress(material_, stress_state(material_, H));
            dealii::Vector<double>& out = computed[q];
            out(0) = sigma[0][0];
            out(1) = sigma[0][1];
            out(2) = sigma[1][0];
            out(3) = sigma[1][1];
            out(4) = sigma[0][0];
            out(5) = sigma[1][1];
            out(6) = sigma[0][1];
            // In-plane von Mises measure sqrt(sxx^2 - sxx syy + syy^2 + 3 sxy^2).
            out(7) = std::sqrt(sigma[0][0] * sigma[0][0] - sigma[0][0] * sigma[1][1] +
                               sigma[1][1] * sigma[1][1] + 3.0 * sigma[0][1] * sigma[0][1]);
        }
    }
    std::vector<std::string> get_names() const override {
        return {"stress",    "stress",    "stress",    "stress",
                "stress_xx", "stress_yy", "stress_xy", "von_mises"};
    }
    std::vector<dealii::DataComponentInterpretation::DataComponentInterpretation>
    get_data_component_interpretation() const override {
        using namespace dealii::DataComponentInterpretation;
        return {component_is_part_of_tensor, component_is_part_of_tensor,
                component_is_part_of_tensor, component_is_part_of_tensor,
                component_is_scalar,         component_is_scalar,
                component_is_scalar,         component_is_scalar};
    }
    dealii::UpdateFlags get_needed_update_flags() const override {
        return dealii::update_gradients;
    }

  private:
    Material material_;
};

} // namespace

SnapshotSeries::SnapshotSeries(std::filesystem::path directory, std::string stem)
    : directory_(std::move(directory)), stem_(std::move(stem)) {}

void SnapshotSeries::write(const ElasticModel& model) {
    using namespace dealii::DataComponentInterpretation;
    const std::vector<DataComponentInterpretation> vector(dim, component_is_part_of_vector);
    dealii::DataOut<dim> data_out;
    data_out.attach_dof_handler(model.dof_handler());
    data_out.add_data_vector(model.displacement(), std::vector<std::string>(dim, "displacement"),
                             dealii::DataOut<dim>::type_dof_data, vector);
    data_out.add_data_vector(model.velocity(), std::vector<std::string>(dim, "velocity"),
                             dealii::DataOut<dim>::type_dof_data, vector);
    const StressPostprocessor stress(model.material());
    data_out.add_data_vector(model.displacement(), stress);
    data_out.build_patches(model.mapping(), model.fe().degree);
    dealii::DataOutBase::VtkFlags flags;
    flags.compression_level = dealii::DataOutBase::VtkFlags::best_speed;
    data_out.set_flags(flags);

    std::ostringstream name;
    name << stem_ << "_" << std::setw(6) << std::setfill('0') << records_.size() << ".vtu";
    {
        std::ofstream out(directory_ / name.str());
        data_out.write_vtu(out);
        if (!out) {
            throw core::Error("cannot write " + (directory_ / name.str()).string());
        }
    }
    records_.emplace_back(model.time(), name.str());
    const std::filesystem::path pvd = directory_ / (stem_ + ".pvd");
    const std::filesystem::path temporary = directory_ / (stem_ + ".pvd.tmp");
    {
        std::ofstream out(temporary);
        dealii::DataOutBase::write_pvd_record(out, records_);
        if (!out) {
            throw core::Error("cannot write " + temporary.string());
        }
    }
    std::filesystem::rename(temporary, pvd);
}

ProbeSet::ProbeSet(const ElasticModel& model, const std::vector<ProbeSettings>& probes)
    : probes_(probes) {
    std::vector<Vec> points;
    for (const ProbeSettings& p : probes_) {
        if (p.type == ProbeSettings::Type::point) {
            try {
                points_ = std::make_unique<PointSampler>(model, std::vector<Vec>{p.position});
            } catch (const core::Error& error) {
                fail_setting(p.table, "position", error.what());
            }
            points.push_back(p.position);
        } else if (p.type == ProbeSettings::Type::reaction) {
            reaction_dofs_.push_back(model.constrained_dofs_in(p.box));
            if (reaction_dofs_.back().empty()) {
                fail_setting(p.table, "lower",
                             "the box holds no constrained node (a reaction "
                             "probe sums the support forces of a boundary)");
            }
        }
    }
    points_ = std::make_unique<PointSampler>(model, points);
}

std::vector<std::string> ProbeSet::columns() const {
    std::vector<std::string> columns;
    for (const ProbeSettings& p : probes_) {
        auto add = [&](std::initializer_list<const char*> quantities) {
            for (const char* q : quantities) {
                columns.push_back(p.name + "." + q);
            }
        };
        switch (p.type) {
        case ProbeSettings::Type::point:
            add({"ux", "uy", "vx", "vy"});
            break;
        case ProbeSettings::Type::reaction:
            add({"fx", "fy"});
            break;
        case ProbeSettings::Type::energy:
            add({"strain", "kinetic", "total", "external_work"});
            break;
        }
    }
    return columns;
}

void ProbeSet::sample(const ElasticModel& model, std::vector<double>& values) const {
    values.clear();
    std::size_t point = 0, reaction = 0;
    for (const ProbeSettings& p : probes_) {
        switch (p.type) {
        case ProbeSettings::Type::point: {
            const Vec u = points_->evaluate(model.displacement(), point);
            const Vec v = points_->evaluate(model.velocity(), point);
            ++point;
            values.insert(values.end(), {u[0], u[1], v[0], v[1]});
            break;
        }
        case ProbeSettings::Type::reaction: {
            const dealii::Tensor<1, dim> r = model.reaction(reaction_dofs_[reaction++]);
            values.insert(values.end(), {r[0], r[1]});
            break;
        }
        case ProbeSettings::Type::energy: {
            const Energies e = model.energies();
            values.insert(values.end(),
                          {e.strain, e.kinetic, e.strain + e.kinetic, e.external_work});
            break;
        }
        }
    }
}

} // namespace fsi::fem
