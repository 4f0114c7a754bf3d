// SnapshotWriter: particle snapshots in HDF5 (C API) plus an XDMF 3 sidecar for ParaView.
// Layout and conventions are documented in fsi/core/output.hpp.

#include "fsi/core/output.hpp"

#include <hdf5.h>

#include <cstdio>
#include <set>
#include <sstream>
#include <system_error>

namespace fsi::core {

namespace {

// Owns one HDF5 identifier and closes it with the matching H5?close function.
class H5Handle {
  public:
    using Closer = herr_t (*)(hid_t);
    H5Handle() = default;
    H5Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
    H5Handle(const H5Handle&) = delete;
    H5Handle& operator=(const H5Handle&) = delete;
    H5Handle(H5Handle&& other) noexcept : id_(other.id_), closer_(other.closer_) {
        other.id_ = H5I_INVALID_HID;
    }
    H5Handle& operator=(H5Handle&& other) noexcept {
        if (this != &other) {
            reset();
            id_ = other.id_;
            closer_ = other.closer_;
            other.id_ = H5I_INVALID_HID;
        }
        return *this;
    }
    ~H5Handle() { reset(); }
    hid_t get() const { return id_; }
    void reset() {
        if (id_ >= 0 && closer_ != nullptr) {
            closer_(id_);
        }
        id_ = H5I_INVALID_HID;
    }

  private:
    hid_t id_ = H5I_INVALID_HID;
    Closer closer_ = nullptr;
};

std::string snapshot_name(std::size_t index) {
    char buffer[32];
    std::snprintf(buffer, sizeof(buffer), "%06zu", index);
    return buffer;
}

std::string format_time(double value) {
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "%.17g", value);
    return buffer;
}

// A symmetric tensor is given in Voigt order: 2D xx, yy, xy; 3D xx, yy, zz, xy, yz, xz.
constexpr int kSymmetricTensorComponents = kDim == 2 ? 3 : 6;
// The (row, column) of each Voigt component in the 3 x 3 tensor.
constexpr int kVoigtRow[6] = {0, 1, kDim == 2 ? 0 : 2, 0, 1, 0};
constexpr int kVoigtColumn[6] = {0, 1, kDim == 2 ? 1 : 2, 1, 2, 2};

bool is_symmetric_tensor(int components) {
    return components == kSymmetricTensorComponents;
}

// Components a field is stored with (see output.hpp): 2D vectors padded to 3, symmetric
// tensors written out as the full 3 x 3 tensor.
int stored_components(int components) {
    if (is_symmetric_tensor(components)) {
        return 9;
    }
    return (kDim == 2 && components == 2) ? 3 : components;
}

// One particle's given components into its stored ones (`stored` zeroed by the caller): a
// vector's padding stays zero; a symmetric tensor goes to both of its mirrored entries, row by
// row (xx, xy, xz, yx, yy, yz, zx, zy, zz), the entries it does not have (zz, yz, xz in 2D)
// stay zero.
void expand_components(const double* given, int components, double* stored) {
    if (!is_symmetric_tensor(components)) {
        for (int c = 0; c < components; ++c) {
            stored[c] = given[c];
        }
        return;
    }
    for (int v = 0; v < components; ++v) {
        stored[3 * kVoigtRow[v] + kVoigtColumn[v]] = given[v];
        stored[3 * kVoigtColumn[v] + kVoigtRow[v]] = given[v];
    }
}

// XDMF attribute type from the number of components the caller gave: Scalar (1), Vector
// (kDim), Tensor (a symmetric tensor, 3 in 2D or 6 in 3D, stored as the full 9; or 9 in 3D);
// anything else is a Matrix, which ParaView reads with its own column count. Not Tensor6:
// ParaView 5.11's two XDMF readers read its 6 values in different orders (its XDMF Reader as
// XDMF's xx, xy, xz, yy, yz, zz, expanded to 9; its Xdmf3 readers pass the 6 on, which VTK
// takes as xx, yy, zz, xy, yz, xz), while all three read a Tensor's 9 values as they are.
const char* xdmf_attribute_type(int components) {
    if (components == 1) {
        return "Scalar";
    }
    if (components == kDim) {
        return "Vector";
    }
    if (is_symmetric_tensor(components) || (kDim == 3 && components == 9)) {
        return "Tensor";
    }
    return "Matrix";
}

struct FieldRecord {
    std::string name;
    int components;        // as given by the caller
    int stored_components; // as stored (2D vectors padded to 3, symmetric tensors 9)
};

struct SnapshotRecord {
    std::string group;
    double time;
    std::size_t count;
    std::vector<FieldRecord> fields;
};

} // namespace

struct SnapshotWriter::Impl {
    std::filesystem::path h5_path;
    std::filesystem::path xdmf_path;
    std::string stem;
    H5Handle file;
    H5Handle snapshots_group;
    H5Handle topology_group;
    std::set<std::size_t> vertex_lists; // particle counts with a /topology/polyvertex_N
    std::vector<SnapshotRecord> records;
    std::vector<double> padded; // reused buffer for padded 2D vectors and full tensors
    // Restart: the records read back from the file list their fields by name; the next write
    // puts them in the writer's order again (the XDMF then reads as before the restart).
    bool reorder_restored = false;
    std::vector<std::string> pending_deletes; // restart: snapshots after the checkpoint

    [[noreturn]] void fail(const std::string& what) const {
        throw Error("HDF5 output '" + h5_path.string() + "': " + what);
    }

    hid_t check(hid_t id, const std::string& what) const {
        if (id < 0) {
            fail(what);
        }
        return id;
    }

    void check_status(herr_t status, const std::string& what) const {
        if (status < 0) {
            fail(what);
        }
    }

    void write_scalar_attribute(hid_t object, const char* name, hid_t type, const void* value,
                                const std::string& where) const {
        H5Handle space(check(H5Screate(H5S_SCALAR), "cannot create dataspace for " + where),
                       H5Sclose);
        H5Handle attribute(
            check(H5Acreate2(object, name, type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                  std::string("cannot create attribute '") + name + "' of " + where),
            H5Aclose);
        check_status(H5Awrite(attribute.get(), type, value),
                     std::string("cannot write attribute '") + name + "' of " + where);
    }

    void write_string_attribute(hid_t object, const char* name, const std::string& value,
                                const std::string& where) const {
        H5Handle type(check(H5Tcopy(H5T_C_S1), "cannot create string type"), H5Tclose);
        check_status(H5Tset_size(type.get(), value.empty() ? 1 : value.size()),
                     "cannot size string type");
        check_status(H5Tset_strpad(type.get(), H5T_STR_NULLTERM), "cannot set string padding");
        // A buffer of at least one byte so that an empty string is a valid attribute.
        std::string buffer = value;
        buffer.push_back('\0');
        write_scalar_attribute(object, name, type.get(), buffer.data(), where);
    }

    // Writes a dataset of `rows` x `columns` values (columns == 0: 1-D dataset of `rows`).
    void write_dataset(hid_t group, const std::string& name, hid_t file_type, hid_t memory_type,
                       const void* data, std::size_t rows, std::size_t columns,
                       const std::string& where) const {
        hsize_t dims[2] = {static_cast<hsize_t>(rows), static_cast<hsize_t>(columns)};
        const int rank = columns == 0 ? 1 : 2;
        H5Handle space(
            check(H5Screate_simple(rank, dims, nullptr), "cannot create dataspace for " + where),
            H5Sclose);
        H5Handle dataset(check(H5Dcreate2(group, name.c_str(), file_type, space.get(), H5P_DEFAULT,
                                          H5P_DEFAULT, H5P_DEFAULT),
                               "cannot create dataset " + where),
                         H5Dclose);
        if (rows > 0) {
            check_status(H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
                         "cannot write dataset " + where);
        }
    }

    void write_field_attributes(hid_t group, const std::string& name, int components,
                                const std::string& unit, const std::string& where) const {
        H5Handle dataset(
            check(H5Dopen2(group, name.c_str(), H5P_DEFAULT), "cannot reopen dataset " + where),
            H5Dclose);
        write_string_attribute(dataset.get(), "unit", unit, where);
        write_scalar_attribute(dataset.get(), "components", H5T_NATIVE_INT, &components, where);
    }

    // Connectivity of a Polyvertex grid of n particles: 0, 1, ..., n-1, stored once per
    // distinct n. XDMF 3 readers do not all generate it when it is missing.
    static std::string vertex_list_path(std::size_t n) {
        return "/topology/polyvertex_" + std::to_string(n);
    }

    void ensure_vertex_list(std::size_t n) {
        if (vertex_lists.count(n) != 0) {
            return;
        }
        std::vector<std::int64_t> vertices(n);
        for (std::size_t i = 0; i < n; ++i) {
            vertices[i] = static_cast<std::int64_t>(i);
        }
        const std::string name = "polyvertex_" + std::to_string(n);
        write_dataset(topology_group.get(), name, H5T_STD_I64LE, H5T_NATIVE_INT64, vertices.data(),
                      n, 0, vertex_list_path(n));
        vertex_lists.insert(n);
    }

    std::string xdmf_text() const {
        const std::string h5_name = h5_path.filename().string();
        std::ostringstream xml;
        xml << "<?xml version=\"1.0\" ?>\n"
            << "<Xdmf Version=\"3.0\">\n"
            << "  <Domain>\n"
            << "    <Grid Name=\"" << stem
            << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
        for (const auto& record : records) {
            const std::string path = h5_name + ":/snapshots/" + record.group + "/";
            const std::string n = std::to_string(record.count);
            xml << "      <Grid Name=\"" << stem << "_" << record.group
                << "\" GridType=\"Uniform\">\n"
                << "        <Time Value=\"" << format_time(record.time) << "\"/>\n"
                << "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
                << "\" NodesPerElement=\"1\">\n"
                << "          <DataItem Dimensions=\"" << n
                << "\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">" << h5_name << ":"
                << vertex_list_path(record.count) << "</DataItem>\n"
                << "        </Topology>\n"
                << "        <Geometry GeometryType=\"" << (kDim == 2 ? "XY" : "XYZ") << "\">\n"
                << "          <DataItem Dimensions=\"" << n << " " << kDim
                << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << path
                << "position</DataItem>\n"
                << "        </Geometry>\n"
                << "        <Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">\n"
                << "          <DataItem Dimensions=\"" << n
                << "\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">" << path
                << "id</DataItem>\n"
                << "        </Attribute>\n";
            for (const auto& field : record.fields) {
                const std::string dims = field.stored_components == 1
                                             ? n
                                             : n + " " + std::to_string(field.stored_components);
                xml << "        <Attribute Name=\"" << field.name << "\" AttributeType=\""
                    << xdmf_attribute_type(field.components) << "\" Center=\"Node\">\n"
                    << "          <DataItem Dimensions=\"" << dims
                    << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << path
                    << field.name << "</DataItem>\n"
                    << "        </Attribute>\n";
            }
            xml << "      </Grid>\n";
        }
        xml << "    </Grid>\n"
            << "  </Domain>\n"
            << "</Xdmf>\n";
        return xml.str();
    }

    // Write to a temporary file and rename it, so a reader never sees a half-written file.
    void write_xdmf() const {
        std::filesystem::path temporary = xdmf_path;
        temporary += ".tmp";
        write_text_file(temporary, xdmf_text());
        std::error_code ec;
        std::filesystem::rename(temporary, xdmf_path, ec);
        if (ec) {
            throw Error("cannot rename '" + temporary.string() + "' to '" + xdmf_path.string() +
                        "': " + ec.message());
        }
    }
};

namespace {

// Field names become HDF5 link names and XML attribute values: keep them plain.
bool is_valid_field_name(const std::string& name) {
    if (name.empty() || name == "id" || name == "position") {
        return false;
    }
    for (const char c : name) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                        (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
        if (!ok) {
            return false;
        }
    }
    return true;
}

} // namespace

SnapshotWriter::SnapshotWriter(const std::filesystem::path& directory, const std::string& stem)
    : impl_(std::make_unique<Impl>()) {
    // HDF5 would print its own error stack on stderr; our errors carry the context instead.
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    impl_->stem = stem;
    impl_->h5_path = directory / (stem + ".h5");
    impl_->xdmf_path = directory / (stem + ".xmf");

    H5Handle access(impl_->check(H5Pcreate(H5P_FILE_ACCESS), "cannot create file access list"),
                    H5Pclose);
#if H5_VERSION_GE(1, 10, 7)
    // No file lock: plotting scripts may read the snapshots of a run that is still going.
    H5Pset_file_locking(access.get(), false, true);
#endif
    impl_->file = H5Handle(impl_->check(H5Fcreate(impl_->h5_path.string().c_str(), H5F_ACC_TRUNC,
                                                  H5P_DEFAULT, access.get()),
                                        "cannot create file (does the directory exist and is "
                                        "it writable?)"),
                           H5Fclose);
    const int dimension = kDim;
    impl_->write_scalar_attribute(impl_->file.get(), "dimension", H5T_NATIVE_INT, &dimension,
                                  "root group");
    impl_->snapshots_group =
        H5Handle(impl_->check(H5Gcreate2(impl_->file.get(), "/snapshots", H5P_DEFAULT, H5P_DEFAULT,
                                         H5P_DEFAULT),
                              "cannot create group /snapshots"),
                 H5Gclose);
    impl_->topology_group = H5Handle(impl_->check(H5Gcreate2(impl_->file.get(), "/topology",
                                                             H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                                                  "cannot create group /topology"),
                                     H5Gclose);
    impl_->check_status(H5Fflush(impl_->file.get(), H5F_SCOPE_GLOBAL), "cannot flush file");
    impl_->write_xdmf();
}

namespace {

// Names of the links of a group, in name order.
std::vector<std::string> link_names(hid_t group) {
    H5G_info_t info;
    std::vector<std::string> names;
    if (H5Gget_info(group, &info) < 0) {
        return names;
    }
    for (hsize_t k = 0; k < info.nlinks; ++k) {
        const ssize_t length =
            H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, k, nullptr, 0, H5P_DEFAULT);
        if (length < 0) {
            continue;
        }
        std::string name(static_cast<std::size_t>(length) + 1, '\0');
        H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, k, name.data(), name.size(),
                           H5P_DEFAULT);
        name.resize(static_cast<std::size_t>(length));
        names.push_back(std::move(name));
    }
    return names;
}

} // namespace

SnapshotWriter::SnapshotWriter(const std::filesystem::path& directory, const std::string& stem,
                               std::size_t keep)
    : impl_(std::make_unique<Impl>()) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    Impl& impl = *impl_;
    impl.stem = stem;
    impl.h5_path = directory / (stem + ".h5");
    impl.xdmf_path = directory / (stem + ".xmf");
    const std::string name = impl.h5_path.string();
    auto refuse = [&](const std::string& why) {
        throw ConfigError("snapshot file '" + name + "' " + why +
                          ": cannot continue it from the checkpoint");
    };
    H5Handle access(impl.check(H5Pcreate(H5P_FILE_ACCESS), "cannot create file access list"),
                    H5Pclose);
#if H5_VERSION_GE(1, 10, 7)
    H5Pset_file_locking(access.get(), false, true);
#endif
    std::error_code ec;
    if (!std::filesystem::is_regular_file(impl.h5_path, ec)) {
        refuse("does not exist");
    }
    impl.file = H5Handle(H5Fopen(name.c_str(), H5F_ACC_RDWR, access.get()), H5Fclose);
    if (impl.file.get() < 0) {
        refuse("cannot be reopened (truncated or damaged?)");
    }
    impl.snapshots_group = H5Handle(H5Gopen2(impl.file.get(), "/snapshots", H5P_DEFAULT), H5Gclose);
    impl.topology_group = H5Handle(H5Gopen2(impl.file.get(), "/topology", H5P_DEFAULT), H5Gclose);
    if (impl.snapshots_group.get() < 0 || impl.topology_group.get() < 0) {
        refuse("has no /snapshots or /topology group");
    }
    const std::vector<std::string> groups = link_names(impl.snapshots_group.get());
    if (groups.size() < keep) {
        refuse("holds " + std::to_string(groups.size()) + " snapshots, the checkpoint " +
               std::to_string(keep));
    }
    for (std::size_t k = 0; k < groups.size(); ++k) {
        if (groups[k] != snapshot_name(k)) {
            refuse("has an unexpected snapshot group '" + groups[k] + "'");
        }
        if (k >= keep) {
            impl.pending_deletes.push_back(groups[k]); // at the first write
        }
    }
    for (std::size_t k = 0; k < keep; ++k) {
        H5Handle group(H5Gopen2(impl.snapshots_group.get(), groups[k].c_str(), H5P_DEFAULT),
                       H5Gclose);
        H5Handle time(H5Aopen(group.get(), "time", H5P_DEFAULT), H5Aclose);
        H5Handle ids(H5Dopen2(group.get(), "id", H5P_DEFAULT), H5Dclose);
        SnapshotRecord record{groups[k], 0.0, 0, {}};
        hsize_t dims[2] = {0, 0};
        if (group.get() < 0 || time.get() < 0 || ids.get() < 0 ||
            H5Aread(time.get(), H5T_NATIVE_DOUBLE, &record.time) < 0) {
            refuse("has an unreadable snapshot " + groups[k]);
        }
        H5Handle id_space(H5Dget_space(ids.get()), H5Sclose);
        H5Sget_simple_extent_dims(id_space.get(), dims, nullptr);
        record.count = static_cast<std::size_t>(dims[0]);
        for (const std::string& field : link_names(group.get())) {
            if (field == "id" || field == "position") {
                continue;
            }
            H5Handle dataset(H5Dopen2(group.get(), field.c_str(), H5P_DEFAULT), H5Dclose);
            H5Handle components(H5Aopen(dataset.get(), "components", H5P_DEFAULT), H5Aclose);
            H5Handle space(H5Dget_space(dataset.get()), H5Sclose);
            int given = 0;
            if (components.get() < 0 || H5Aread(components.get(), H5T_NATIVE_INT, &given) < 0) {
                refuse("has an unreadable field " + groups[k] + "/" + field);
            }
            dims[1] = 0;
            const int rank = H5Sget_simple_extent_dims(space.get(), dims, nullptr);
            record.fields.push_back({field, given, rank == 2 ? static_cast<int>(dims[1]) : 1});
        }
        impl.records.push_back(std::move(record));
    }
    for (const std::string& list : link_names(impl.topology_group.get())) {
        const std::string prefix = "polyvertex_";
        if (list.rfind(prefix, 0) == 0) {
            impl.vertex_lists.insert(std::stoul(list.substr(prefix.size())));
        }
    }
    impl.reorder_restored = keep > 0;
}

SnapshotWriter::~SnapshotWriter() = default;
SnapshotWriter::SnapshotWriter(SnapshotWriter&&) noexcept = default;
SnapshotWriter& SnapshotWriter::operator=(SnapshotWriter&&) noexcept = default;

void SnapshotWriter::write(double time, std::int64_t step, std::span<const ParticleId> ids,
                           std::span<const Vec> positions, std::span<const FieldView> fields) {
    Impl& impl = *impl_;
    const std::size_t count = ids.size();
    const std::string group_name = snapshot_name(impl.records.size());
    const std::string group_path = "/snapshots/" + group_name;

    // Internal consistency of the call, checked before anything is written.
    if (positions.size() != count) {
        impl.fail("snapshot " + group_path + ": " + std::to_string(count) + " ids but " +
                  std::to_string(positions.size()) + " positions (internal error)");
    }
    std::set<std::string> names;
    for (const auto& field : fields) {
        if (!is_valid_field_name(field.name)) {
            impl.fail("snapshot " + group_path + ": invalid field name '" + field.name +
                      "' (letters, digits, _ - . only; not 'id' or 'position')");
        }
        if (!names.insert(field.name).second) {
            impl.fail("snapshot " + group_path + ": field '" + field.name + "' given twice");
        }
        if (field.components < 1 ||
            field.data.size() != count * static_cast<std::size_t>(field.components)) {
            impl.fail("snapshot " + group_path + ": field '" + field.name + "' has " +
                      std::to_string(field.data.size()) + " values for " + std::to_string(count) +
                      " particles x " + std::to_string(field.components) +
                      " components (internal error)");
        }
    }

    for (const std::string& later : impl.pending_deletes) {
        impl.check_status(H5Ldelete(impl.snapshots_group.get(), later.c_str(), H5P_DEFAULT),
                          "cannot remove snapshot " + later + " (after the checkpoint)");
    }
    impl.pending_deletes.clear();
    if (impl.reorder_restored) {
        impl.reorder_restored = false;
        for (SnapshotRecord& restored : impl.records) {
            std::vector<FieldRecord> ordered;
            for (const auto& field : fields) {
                for (const FieldRecord& have : restored.fields) {
                    if (have.name == field.name) {
                        ordered.push_back(have);
                    }
                }
            }
            if (ordered.size() == restored.fields.size()) {
                restored.fields = std::move(ordered);
            }
        }
    }
    impl.ensure_vertex_list(count);
    H5Handle group(impl.check(H5Gcreate2(impl.snapshots_group.get(), group_name.c_str(),
                                         H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                              "cannot create group " + group_path),
                   H5Gclose);
    SnapshotRecord record{group_name, time, count, {}};
    try {
        impl.write_scalar_attribute(group.get(), "time", H5T_NATIVE_DOUBLE, &time, group_path);
        impl.write_scalar_attribute(group.get(), "step", H5T_NATIVE_INT64, &step, group_path);

        static_assert(sizeof(ParticleId) == sizeof(std::int64_t));
        impl.write_dataset(group.get(), "id", H5T_STD_I64LE, H5T_NATIVE_INT64, ids.data(), count, 0,
                           group_path + "/id");
        // Eigen fixed-size vectors of doubles are stored contiguously (no padding for 2 or 3).
        static_assert(sizeof(Vec) == kDim * sizeof(double));
        impl.write_dataset(group.get(), "position", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                           positions.empty() ? nullptr : positions.data()->data(), count, kDim,
                           group_path + "/position");

        record.fields.reserve(fields.size());
        for (const auto& field : fields) {
            const std::string where = group_path + "/" + field.name;
            const int stored = stored_components(field.components);
            const double* data = field.data.data();
            if (stored != field.components) {
                impl.padded.assign(count * static_cast<std::size_t>(stored), 0.0);
                for (std::size_t i = 0; i < count; ++i) {
                    expand_components(&field.data[i * field.components], field.components,
                                      &impl.padded[i * stored]);
                }
                data = impl.padded.data();
            }
            impl.write_dataset(group.get(), field.name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data,
                               count, stored == 1 ? 0 : static_cast<std::size_t>(stored), where);
            impl.write_field_attributes(group.get(), field.name, field.components, field.unit,
                                        where);
            record.fields.push_back({field.name, field.components, stored});
        }
    } catch (const Error&) {
        // Unlink the half-written snapshot, so the file lists only complete ones and the next
        // write can reuse the name.
        group.reset();
        H5Ldelete(impl.snapshots_group.get(), group_name.c_str(), H5P_DEFAULT);
        throw;
    }
    group.reset();
    impl.check_status(H5Fflush(impl.file.get(), H5F_SCOPE_GLOBAL),
                      "cannot flush after " + group_path);
    impl.records.push_back(std::move(record));
    impl.write_xdmf();
}

std::size_t SnapshotWriter::snapshot_count() const {
    return impl_->records.size();
}

std::filesystem::path SnapshotWriter::h5_path() const {
    return impl_->h5_path;
}

std::filesystem::path SnapshotWriter::xdmf_path() const {
    return impl_->xdmf_path;
}

} // namespace fsi::core
