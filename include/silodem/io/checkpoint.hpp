#pragma once
// Checkpoint files: the whole state of a run in one HDF5 file, written collectively by all ranks to a
// temporary name and renamed when complete, so a crash while writing leaves the previous one intact.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "silodem/parallel/context.hpp"

namespace silodem::io {

class CheckpointWriter {
 public:
  // Collective; creates `path`.tmp (and its parent folders).
  CheckpointWriter(const parallel::Context& context, const std::string& path);
  ~CheckpointWriter();  // without commit(): removes the temporary file
  CheckpointWriter(const CheckpointWriter&) = delete;
  CheckpointWriter& operator=(const CheckpointWriter&) = delete;

  // Values that are the same on every rank: rank 0 writes them.
  void attribute(const std::string& name, std::int64_t value);
  void attribute(const std::string& name, const std::string& value);
  void global(const std::string& name, std::span<const double> values);
  void global(const std::string& name, std::span<const std::int64_t> values);
  void text(const std::string& name, const std::string& value);  // any length (attributes stop at 64 KB)
  // Each rank's rows of `columns` values, concatenated in rank order. Collective.
  void rows(const std::string& name, std::span<const double> mine, int columns);
  void rows(const std::string& name, std::span<const std::int64_t> mine, int columns);
  void rows(const std::string& name, std::span<const std::uint64_t> mine, int columns);
  void rows(const std::string& name, std::span<const std::int32_t> mine, int columns);
  // Collective: closes the file and renames it over `path`.
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class CheckpointReader {
 public:
  // Collective; throws std::runtime_error naming the file when it is not a readable silodem checkpoint.
  CheckpointReader(const parallel::Context& context, const std::string& path);
  ~CheckpointReader();
  CheckpointReader(const CheckpointReader&) = delete;
  CheckpointReader& operator=(const CheckpointReader&) = delete;

  std::int64_t integerAttribute(const std::string& name) const;
  std::string stringAttribute(const std::string& name) const;
  std::uint64_t rowCount(const std::string& name) const;
  std::string text(const std::string& name) const;
  // Rows [first, first + count) (whole dataset by default), flattened.
  std::vector<double> doubles(const std::string& name, std::uint64_t first = 0, std::uint64_t count = ~0ull) const;
  std::vector<std::int64_t> integers(const std::string& name, std::uint64_t first = 0,
                                     std::uint64_t count = ~0ull) const;
  std::vector<std::uint64_t> unsignedIntegers(const std::string& name, std::uint64_t first = 0,
                                              std::uint64_t count = ~0ull) const;
  std::vector<std::int32_t> smallIntegers(const std::string& name, std::uint64_t first = 0,
                                          std::uint64_t count = ~0ull) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace silodem::io
