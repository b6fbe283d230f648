#include "silodem/io/render_snapshot.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "hdf5_handle.hpp"
#include "silodem/contact/wall_stress.hpp"
#include "silodem/core/error.hpp"
#include "silodem/render/frame.hpp"

namespace silodem::io {
namespace {


class Reader {
 public:
  Reader(MPI_Comm comm, const std::string& path) : path_(path) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    int exists = std::filesystem::exists(path) ? 1 : 0;
    MPI_Allreduce(MPI_IN_PLACE, &exists, 1, MPI_INT, MPI_MIN, comm);
    if (!exists) throw InputError({path}, "no such file (give the output file of a run, [output] file)");
    const Handle access = collectiveFileAccess(comm);
    const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, access.get());
    if (id < 0) throw InputError({path}, "cannot be opened as HDF5 (" + hdf5Reason() + ")");
    file_ = Handle(id, H5Fclose);
  }

  [[noreturn]] void fail(const std::string& what) const {
    const std::string reason = hdf5Reason();
    throw InputError({path_}, what + (reason.empty() ? "" : " (" + reason + ")"));
  }
  bool exists(const std::string& name) const {
    // Each step of the path must exist for H5Lexists to answer.
    std::size_t slash = 0;
    while ((slash = name.find('/', slash + 1)) != std::string::npos)
      if (H5Lexists(file_.get(), name.substr(0, slash).c_str(), H5P_DEFAULT) <= 0) return false;
    return H5Lexists(file_.get(), name.c_str(), H5P_DEFAULT) > 0;
  }
  hid_t file() const { return file_.get(); }

  // Rows [first, first + count) of a dataset of rank 1 to 3, flattened; `columns` checks a row's size.
  template <class T>
  std::vector<T> rows(const std::string& name, std::uint64_t first, std::uint64_t count, hsize_t columns) const {
    const hid_t id = H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT);
    if (id < 0) fail("dataset " + name + " is missing");
    Handle dataset(id, H5Dclose);
    Handle space(H5Dget_space(dataset.get()), H5Sclose);
    const int rankCount = H5Sget_simple_extent_ndims(space.get());
    std::array<hsize_t, largestRowRank> dims{}, start{}, size{};
    dims.fill(1), size.fill(1);
    start[0] = first, size[0] = count;
    if (rankCount < 1 || rankCount > largestRowRank || H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0)
      fail("dataset " + name + " has the wrong shape");
    hsize_t perRow = 1;
    for (int d = 1; d < rankCount; ++d) {
      perRow *= dims[d];
      size[d] = dims[d];
    }
    if (perRow != columns || first + count > dims[0]) fail("dataset " + name + " has the wrong shape");
    std::vector<T> values(count * perRow);
    if (values.empty()) return values;
    H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr, size.data(), nullptr);
    Handle memory(H5Screate_simple(rankCount, size.data(), nullptr), H5Sclose);
    if (H5Dread(dataset.get(), nativeType<T>(), memory.get(), space.get(), H5P_DEFAULT, values.data()) < 0)
      fail("reading " + name);
    return values;
  }

  std::uint64_t rowCount(const std::string& name) const {
    const hid_t id = H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT);
    if (id < 0) fail("dataset " + name + " is missing");
    Handle dataset(id, H5Dclose);
    Handle space(H5Dget_space(dataset.get()), H5Sclose);
    std::array<hsize_t, largestRowRank> dims{};
    if (H5Sget_simple_extent_ndims(space.get()) > largestRowRank ||
        H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 1)
      fail("dataset " + name + " has no rows");
    return dims[0];
  }

  template <class T>
  T attribute(const std::string& object, const char* name) const {
    T value{};
    const hid_t id = H5Aopen_by_name(file_.get(), object.c_str(), name, H5P_DEFAULT, H5P_DEFAULT);
    if (id < 0) fail("attribute " + object + " " + name + " is missing");
    Handle a(id, H5Aclose);
    if (H5Aread(a.get(), nativeType<T>(), &value) < 0) fail("reading attribute " + object + " " + name);
    return value;
  }
  template <class T, std::size_t N>
  std::array<T, N> attributeArray(const std::string& object, const char* name) const {
    std::array<T, N> value{};
    const hid_t id = H5Aopen_by_name(file_.get(), object.c_str(), name, H5P_DEFAULT, H5P_DEFAULT);
    if (id < 0) fail("attribute " + object + " " + name + " is missing");
    Handle a(id, H5Aclose);
    if (H5Aread(a.get(), nativeType<T>(), value.data()) < 0) fail("reading attribute " + object + " " + name);
    return value;
  }

  std::vector<std::string> names(const std::string& name) const {
    const hid_t id = H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT);
    if (id < 0) fail("dataset " + name + " is missing");
    Handle dataset(id, H5Dclose);
    Handle type(H5Dget_type(dataset.get()), H5Tclose);
    const std::size_t width = H5Tget_size(type.get());
    const std::uint64_t count = rowCount(name);
    std::vector<char> cells(width * count + 1, '\0');
    if (count > 0 && H5Dread(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, cells.data()) < 0)
      fail("reading " + name);
    std::vector<std::string> list;
    for (std::uint64_t i = 0; i < count; ++i) {
      std::string s(cells.data() + i * width, width);
      list.push_back(s.substr(0, s.find('\0')));
    }
    return list;
  }

 private:
  std::string path_;
  Handle file_;
};

// The load map's cells of each wall (where the snapshot saw the wall), as faces coloured by the pressure
// of the series row nearest the snapshot's time; the walls themselves keep only their edges.
void addPressureCells(const Reader& in, const std::string& path, double time, std::uint64_t wallCount,
                      render::FrameData& frame) {
  if (!in.exists("/series/wall_map_pressure"))
    throw InputError({path}, "walls coloured by pressure need the run's load maps: add map = { rows = R, "
                             "columns = C } to the scene's [output.wall_stress]");
  const int rows = in.attribute<std::int32_t>("/wall_stress", "map_rows");
  const int columns = in.attribute<std::int32_t>("/wall_stress", "map_columns");
  const std::uint64_t seriesRows = in.rowCount("/series/time");
  const auto times = in.rows<double>("/series/time", 0, seriesRows, 1);
  std::uint64_t nearest = 0;
  for (std::uint64_t k = 1; k < seriesRows; ++k)
    if (std::abs(times[k] - time) < std::abs(times[nearest] - time)) nearest = k;
  const hsize_t cells = wallCount * static_cast<hsize_t>(rows) * columns;
  const auto pressure = in.rows<double>("/series/wall_map_pressure", nearest, 1, cells);
  const auto start = in.rows<double>("/walls/vertices", 0, wallCount, 12);
  for (std::uint64_t w = 0; w < wallCount; ++w) {
    const render::FrameData::WallShape shape = frame.walls[w];  // a copy: the cells are appended
    frame.walls[w].face = false;
    std::vector<Vec3> initial;
    for (int v = 0; v < shape.vertexCount; ++v)
      initial.emplace_back(start[12 * w + 3 * v], start[12 * w + 3 * v + 1], start[12 * w + 3 * v + 2]);
    const geometry::Wall atStart(initial, 0, true);
    const geometry::Wall now(std::vector<Vec3>(shape.vertices.begin(), shape.vertices.begin() + shape.vertexCount), 0,
                             true);
    const auto map = contact::MapFrame::of(atStart, rows, columns);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < columns; ++c) {
        const std::vector<Vec3> piece = map.cellPolygon(now, r, c);
        for (std::size_t k = 1; k + 1 < piece.size(); ++k) {  // a fan of triangles: the renderer draws 3 or 4
          render::FrameData::WallShape cell;
          cell.vertexCount = 3;
          cell.vertices = {piece[0], piece[k], piece[k + 1], Vec3::Zero()};
          cell.active = shape.active;
          cell.edges = false;
          cell.value = pressure[(w * rows + r) * columns + c];
          frame.walls.push_back(cell);
        }
      }
  }
}

std::vector<Vec3> vectors(const std::vector<double>& flat) {
  std::vector<Vec3> v(flat.size() / 3);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = Vec3(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
  return v;
}

}  // namespace

RenderSnapshot readRenderSnapshot(const std::string& path, const SnapshotChoice& choice,
                                  const render::ViewOptions& view, const parallel::Context& context) {
  Reader in(parallel::communicator(context), path);
  if (!in.exists("/snapshots")) throw InputError({path}, "not a silodem output file (no /snapshots group)");
  H5G_info_t info;
  if (H5Gget_info_by_name(in.file(), "/snapshots", &info, H5P_DEFAULT) < 0) in.fail("reading /snapshots");
  const int count = static_cast<int>(info.nlinks);
  if (count == 0) throw InputError({path}, "has no snapshots (the run wrote none before it ended)");
  auto groupName = [](int k) {
    char name[32];
    std::snprintf(name, sizeof name, "/snapshots/%06d", k);
    return std::string(name);
  };
  RenderSnapshot result;
  if (choice.time) {
    double best = INFINITY;
    for (int k = 0; k < count; ++k) {
      const double t = in.attribute<double>(groupName(k), "time");
      if (std::abs(t - *choice.time) < best) {
        best = std::abs(t - *choice.time);
        result.index = k;
      }
    }
  } else {
    const std::int64_t k = choice.index.value_or(-1);
    if (k < -count || k >= count)
      throw InputError({path}, "--snapshot " + std::to_string(k) + " is not in the file: it has snapshots 0 to " +
                                   std::to_string(count - 1) + " (-1 is the last)");
    result.index = static_cast<int>(k < 0 ? count + k : k);
  }
  const std::string group = groupName(result.index);
  result.time = in.attribute<double>(group, "time");
  result.step = in.attribute<std::int64_t>(group, "step");

  const std::uint64_t n = in.rowCount(group + "/id");
  result.particles = n;
  const auto ranks = static_cast<std::uint64_t>(context.size()), me = static_cast<std::uint64_t>(context.rank());
  const std::uint64_t first = n * me / ranks, mine = n * (me + 1) / ranks - first;
  render::FrameData& frame = result.frame;
  frame.position = vectors(in.rows<double>(group + "/position", first, mine, 3));
  frame.radius = in.rows<double>(group + "/radius", first, mine, 1);

  using render::ColorField;
  std::vector<Vec3> velocity;
  std::vector<std::uint64_t> id;
  std::vector<std::int32_t> material, contactCount, rank;
  render::FieldInputs inputs;
  switch (view.color) {
    case ColorField::Speed: velocity = vectors(in.rows<double>(group + "/velocity", first, mine, 3)); break;
    case ColorField::Id: id = in.rows<std::uint64_t>(group + "/id", first, mine, 1); break;
    case ColorField::Material:
      material = in.rows<std::int32_t>(group + "/material", first, mine, 1);
      inputs.materialNames = in.names("/materials/name");
      break;
    case ColorField::Rank:
      if (in.exists(group + "/rank")) {
        rank = in.rows<std::int32_t>(group + "/rank", first, mine, 1);
        std::int32_t highest = 0;
        for (std::int32_t r : rank) highest = std::max(highest, r);
        inputs.rankCount = static_cast<int>(context.max(static_cast<double>(highest))) + 1;
      }
      break;
    case ColorField::Contacts:
      if (in.exists(group + "/contact_count"))
        contactCount = in.rows<std::int32_t>(group + "/contact_count", first, mine, 1);
      break;
    case ColorField::Radius:
    case ColorField::Grey: break;
  }
  inputs.velocity = velocity;
  inputs.id = id;
  inputs.material = material;
  inputs.contactCount = contactCount;
  inputs.rank = rank;
  try {
    render::fillField(frame, view.color, inputs);
  } catch (const InputError& e) {
    throw InputError({path}, std::string(e.what()));
  }

  if (view.forces) {
    const std::string c = group + "/contacts";
    if (!in.exists(c))
      throw InputError({path}, "snapshot " + std::to_string(result.index) +
                                   " has no contacts, which --forces draws: set "
                                   "[output] contacts = true in the scene and run it again (with contacts_every, "
                                   "draw a snapshot at one of its multiples)");
    const std::uint64_t pairs = in.rowCount(c + "/pair_normal_force"), walls = in.rowCount(c + "/wall_normal_force");
    const std::uint64_t pairFirst = pairs * me / ranks, pairCount = pairs * (me + 1) / ranks - pairFirst;
    const auto ends = in.rows<double>(c + "/pair_position", pairFirst, pairCount, 6);
    const auto radii = in.rows<double>(c + "/pair_radius", pairFirst, pairCount, 2);
    const auto force = in.rows<double>(c + "/pair_normal_force", pairFirst, pairCount, 1);
    for (std::uint64_t k = 0; k < pairCount; ++k)
      frame.pairLines.push_back({Vec3(ends[6 * k], ends[6 * k + 1], ends[6 * k + 2]),
                                 Vec3(ends[6 * k + 3], ends[6 * k + 4], ends[6 * k + 5]), radii[2 * k],
                                 radii[2 * k + 1], force[k]});
    const std::uint64_t wallFirst = walls * me / ranks, wallCount = walls * (me + 1) / ranks - wallFirst;
    const auto centre = vectors(in.rows<double>(c + "/wall_centre", wallFirst, wallCount, 3));
    const auto point = vectors(in.rows<double>(c + "/wall_point", wallFirst, wallCount, 3));
    const auto radius = in.rows<double>(c + "/wall_radius", wallFirst, wallCount, 1);
    const auto wallForce = in.rows<double>(c + "/wall_normal_force", wallFirst, wallCount, 1);
    for (std::uint64_t k = 0; k < wallCount; ++k)
      frame.wallLines.push_back({centre[k], point[k], radius[k], 0.0, wallForce[k]});
  }

  const std::uint64_t wallCount = in.exists("/walls/vertices") ? in.rowCount("/walls/vertices") : 0;
  if (wallCount > 0) {
    // Moving walls: where the snapshot saw them.
    const std::string where = in.exists(group + "/wall_vertices") ? group + "/wall_vertices" : "/walls/vertices";
    const auto vertices = in.rows<double>(where, 0, wallCount, 12);
    std::vector<std::int32_t> active(wallCount, 1);
    if (in.exists(group + "/wall_active")) active = in.rows<std::int32_t>(group + "/wall_active", 0, wallCount, 1);
    for (std::uint64_t w = 0; w < wallCount; ++w) {
      render::FrameData::WallShape shape;
      shape.vertexCount = std::isnan(vertices[12 * w + 9]) ? 3 : 4;
      for (int v = 0; v < shape.vertexCount; ++v)
        shape.vertices[v] = Vec3(vertices[12 * w + 3 * v], vertices[12 * w + 3 * v + 1], vertices[12 * w + 3 * v + 2]);
      shape.active = active[w] != 0;
      frame.walls.push_back(shape);
    }
  }
  if (view.wallColor == render::WallColor::Pressure) addPressureCells(in, path, result.time, wallCount, frame);

  const std::string domains = group + "/domains";
  if ((view.cells != render::CellStyle::None || view.domains) && !in.exists(domains))
    throw InputError({path}, "snapshot " + std::to_string(result.index) +
                                 " has no cell grid (written by an older silodem); leave out cells and domains");
  if (view.cells != render::CellStyle::None) {
    const auto origin = in.attributeArray<double, 3>(domains, "cell_origin");
    const auto edge = in.attributeArray<double, 3>(domains, "cell_edge");
    const auto dims = in.attributeArray<std::int32_t, 3>(domains, "cell_dims");
    frame.cells =
        render::cellBoxes(Vec3(origin[0], origin[1], origin[2]), Vec3(edge[0], edge[1], edge[2]),
                          {dims[0], dims[1], dims[2]}, view.cells, frame.position, context.rank(), context.size());
  }
  if (view.domains && context.isRoot()) {
    const std::uint64_t blocks = in.rowCount(domains + "/rank");
    const auto lo = vectors(in.rows<double>(domains + "/min", 0, blocks, 3));
    const auto hi = vectors(in.rows<double>(domains + "/max", 0, blocks, 3));
    const auto owner = in.rows<std::int32_t>(domains + "/rank", 0, blocks, 1);
    for (std::uint64_t b = 0; b < blocks; ++b) frame.domains.push_back({{lo[b], hi[b]}, owner[b]});
  }
  return result;
}

}  // namespace silodem::io
