#pragma once
// Run output:
//  - <dir>/<stem>.h5 : HDF5 particle snapshots, one file per process per run, group
//    /snapshots/NNNNNN with attributes time [s] and step, datasets id (N), position (N x D),
//    and one dataset per field (N or N x components), all float64 except id (int64).
//    The file is flushed after every snapshot, so a crash keeps what was written.
//    Each field dataset carries a string attribute `unit` (SI, may be empty) and an int
//    attribute `components`. In 2D a 2-component field (a vector) is stored N x 3 with a zero
//    third column, because ParaView (VTK) treats an array as a vector (active vectors,
//    glyphs, Vector attribute of the XDMF 3 reader) only with 3 components; `components` = 2
//    tells readers to drop the padding (scripts/fsiplot does). A symmetric tensor (3
//    components in 2D, 6 in 3D, given in Voigt order: 2D xx, yy, xy; 3D xx, yy, zz, xy, yz,
//    xz) is stored N x 9, the full 3 x 3 tensor row by row (xx, xy, xz, yx, yy, yz, zx, zy,
//    zz; in 2D zz, yz, xz are 0, the model has none), so that ParaView shows it as a tensor;
//    `components` = 3 / 6 tells readers it is one (scripts/fsiplot turns it back into the
//    Voigt components). The root group has int attribute
//    `dimension`; /topology/polyvertex_N (int64 0..N-1, one per distinct N) is the XDMF
//    connectivity.
//  - <dir>/<stem>.xmf : XDMF 3 sidecar describing every snapshot as a Polyvertex grid of a
//    temporal collection; ParaView opens it as a time series. Rewritten (temp file + rename)
//    after each snapshot. Attribute types by the components given: 1 Scalar, kDim Vector,
//    a symmetric tensor (3 in 2D, 6 in 3D) or 9 in 3D Tensor (9 values; not Tensor6, whose 6
//    values ParaView's XDMF readers read in different orders), anything else Matrix
//    (ParaView then keeps the column count).
//  - <dir>/probes.csv : header `t,<probe>.<quantity>,...` (SI units), one row per probe
//    interval, flushed row by row.
//  - <dir>/config.resolved.toml : the configuration that ran (written by the solver).

#include "fsi/core/error.hpp"
#include "fsi/core/log.hpp"
#include "fsi/core/types.hpp"

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace fsi::core {

// Create `dir` (and parents). If it exists and is not empty, throw Error unless force.
void prepare_output_directory(const std::filesystem::path& dir, bool force);

// Write a whole text file (throws Error naming the file on failure).
void write_text_file(const std::filesystem::path& file, const std::string& content);

// One per-particle field of a snapshot: data holds N * components values, particle-major.
struct FieldView {
    std::string name;
    std::span<const double> data;
    int components = 1;
    std::string unit = {}; // SI unit written as dataset attribute, e.g. "Pa", "m/s"
};

class SnapshotWriter {
  public:
    // Creates <directory>/<stem>.h5 (truncating) and <directory>/<stem>.xmf.
    SnapshotWriter(const std::filesystem::path& directory, const std::string& stem);
    // Restart: reopens an existing <directory>/<stem>.h5 to keep its first `keep` snapshots;
    // the first write() removes any later ones (written after the checkpoint; until then the
    // file is left as it is) and continues the series, the XDMF rewritten. Throws ConfigError
    // naming the file if it cannot be read or holds fewer than `keep` snapshots.
    SnapshotWriter(const std::filesystem::path& directory, const std::string& stem,
                   std::size_t keep);
    ~SnapshotWriter();
    SnapshotWriter(const SnapshotWriter&) = delete;
    SnapshotWriter& operator=(const SnapshotWriter&) = delete;
    SnapshotWriter(SnapshotWriter&&) noexcept; // a moved-from writer may only be destroyed
    SnapshotWriter& operator=(SnapshotWriter&&) noexcept;

    void write(double time, std::int64_t step, std::span<const ParticleId> ids,
               std::span<const Vec> positions, std::span<const FieldView> fields);
    std::size_t snapshot_count() const;
    std::filesystem::path h5_path() const;
    std::filesystem::path xdmf_path() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

class ProbeWriter {
  public:
    // columns: "<probe>.<quantity>" names, without the leading "t".
    ProbeWriter(const std::filesystem::path& file, std::vector<std::string> columns);
    // Restart: continue an existing file after its first `keep_bytes` bytes (its size at the
    // checkpoint, size()): the first write() drops the later rows and appends (the file is
    // untouched until then). Throws ConfigError naming the file if it is shorter or its header
    // is not these columns.
    ProbeWriter(const std::filesystem::path& file, std::vector<std::string> columns,
                std::uintmax_t keep_bytes);
    void write(double time, std::span<const double> values); // values.size() == columns
    const std::vector<std::string>& columns() const { return columns_; }
    // Bytes written to the file so far (header included): what a checkpoint records.
    std::uintmax_t size() const { return size_; }

  private:
    std::string header() const;
    void check_columns() const;
    std::ofstream out_;
    std::filesystem::path file_;
    std::vector<std::string> columns_;
    std::uintmax_t size_ = 0;
    bool pending_truncate_ = false; // restart: cut back to size_ at the first write
};

// Restart of a text output (probes.csv, windows.csv): drop everything after its first
// `keep_bytes` bytes. Throws ConfigError naming the file if it is missing or shorter.
void truncate_output_file(const std::filesystem::path& file, std::uintmax_t keep_bytes);

} // namespace fsi::core
