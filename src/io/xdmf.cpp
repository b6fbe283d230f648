#include "silodem/io/xdmf.hpp"

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string_view>

namespace silodem::io {
namespace {

// A dataset as XDMF sees it; the types match what OutputFile writes (docs/output-format.md).
struct Field {
  const char* name;  // its path below the snapshot's group, or from the root when it starts with '/'
  const char* attributeType;
  const char* numberType;
  int precision;   // bytes
  int components;  // per row; 1: a scalar
  const char* label = nullptr;  // the array's name in ParaView; nullptr: the dataset's
};
constexpr Field particleFields[] = {
    {"velocity", "Vector", "Float", 8, 3}, {"angular_velocity", "Vector", "Float", 8, 3},
    {"radius", "Scalar", "Float", 8, 1},   {"id", "Scalar", "UInt", 8, 1},
    {"material", "Scalar", "Int", 4, 1},   {"rank", "Scalar", "Int", 4, 1},
};
constexpr Field position = {"position", nullptr, "Float", 8, 3};
constexpr Field vertex = {"vertex", nullptr, "Int", 8, 1};  // each row's index: the vertex cells
constexpr Field contactCount = {"contact_count", "Scalar", "Int", 4, 1};
constexpr Field wallFields[] = {{"/walls/index", "Scalar", "Int", 4, 1, "wall"},
                                {"wall_active", "Scalar", "Int", 4, 1, "active"}};
constexpr Field wallLoadFields[] = {{"wall_mean_pressure", "Scalar", "Float", 8, 1, "pressure"},
                                    {"wall_mean_shear", "Scalar", "Float", 8, 1, "shear"}};
constexpr Field lineFields[] = {{"contacts/line_normal_force", "Scalar", "Float", 8, 1, "normal_force"},
                                {"contacts/line_kind", "Scalar", "Int", 4, 1, "kind"},
                                {"contacts/line_particle_id", "Vector", "Int", 8, 2, "particle_id"},
                                {"contacts/line_wall", "Scalar", "Int", 4, 1, "wall"}};

std::string escaped(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

// Shortest text that reads back as the same double, so times match the file's attributes exactly.
std::string exact(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

struct Writer {
  std::string xml;
  std::string h5FileName;
  std::string group;  // the snapshot's

  void item(const Field& field, std::uint64_t rows, const char* indent) {
    const std::string path = field.name[0] == '/' ? field.name : group + "/" + field.name;
    std::string dimensions = std::to_string(rows);
    if (field.components > 1) dimensions += ' ' + std::to_string(field.components);
    xml += indent;
    xml += "<DataItem Dimensions=\"" + dimensions + "\" NumberType=\"" + field.numberType + "\" Precision=\"" +
           std::to_string(field.precision) + "\" Format=\"HDF\">" + escaped(h5FileName + ":" + path) + "</DataItem>\n";
  }
  void topology(const char* type, std::uint64_t cells, const char* nodesPerCell, const Field& connectivity,
                std::uint64_t entries) {
    xml += std::string("          <Topology TopologyType=\"") + type + "\" NumberOfElements=\"" + std::to_string(cells) +
           "\"" + (nodesPerCell ? std::string(" NodesPerElement=\"") + nodesPerCell + "\"" : "") + ">\n";
    item(connectivity, entries, "            ");
    xml += "          </Topology>\n";
  }
  void geometry(const Field& points, std::uint64_t rows) {
    xml += "          <Geometry GeometryType=\"XYZ\">\n";
    item(points, rows, "            ");
    xml += "          </Geometry>\n";
  }
  void attribute(const Field& field, std::uint64_t rows, const char* centre) {
    xml += std::string("          <Attribute Name=\"") + displayName(field) + "\" AttributeType=\"" + field.attributeType +
           "\" Center=\"" + centre + "\">\n";
    item(field, rows, "            ");
    xml += "          </Attribute>\n";
  }
  // What ParaView lists: the label, or the dataset's name.
  static std::string displayName(const Field& field) { return field.label ? field.label : field.name; }
  void uniform(const char* name) { xml += std::string("        <Grid Name=\"") + name + "\" GridType=\"Uniform\">\n"; }
  void end() { xml += "        </Grid>\n"; }
};

std::string document(const std::string& h5FileName, const XdmfWalls& walls, const std::vector<XdmfSnapshot>& snapshots) {
  Writer out{"", h5FileName, ""};
  out.xml =
      "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
      "<Xdmf xmlns:xi=\"http://www.w3.org/2001/XInclude\" Version=\"3.0\">\n"
      "  <Domain>\n"
      "    <Grid Name=\"run\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const XdmfSnapshot& snapshot : snapshots) {
    if (snapshot.count == 0 && walls.count == 0) continue;  // see the header: no zero-size DataItems
    out.group = snapshot.group;
    while (out.group.size() > 1 && out.group.back() == '/') out.group.pop_back();
    const std::string name = out.group.substr(out.group.find_last_of('/') + 1);
    out.xml += "      <Grid Name=\"" + escaped(name) + "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n";
    out.xml += "        <Time Value=\"" + exact(snapshot.time) + "\"/>\n";
    if (snapshot.count > 0) {
      out.uniform("particles");
      // Explicit connectivity: without it ParaView makes points but no cells, and draws nothing.
      out.topology("Polyvertex", snapshot.count, "1", vertex, snapshot.count);
      out.geometry(position, snapshot.count);
      for (const Field& field : particleFields) out.attribute(field, snapshot.count, "Node");
      if (snapshot.contacts) out.attribute(contactCount, snapshot.count, "Node");
      out.end();
    }
    if (walls.count > 0) {
      out.uniform("walls");
      out.topology("Mixed", walls.count, nullptr, {"/walls/cells", nullptr, "Int", 8, 1}, walls.cellEntries);
      out.geometry({snapshot.movingWalls ? "wall_points" : "/walls/points", nullptr, "Float", 8, 3}, walls.points);
      for (const Field& field : wallFields) out.attribute(field, walls.count, "Cell");
      if (snapshot.wallLoads)
        for (const Field& field : wallLoadFields) out.attribute(field, walls.count, "Cell");
      out.end();
    }
    if (snapshot.contactLines > 0) {
      out.uniform("contacts");
      out.topology("Polyline", snapshot.contactLines, "2", {"contacts/line_nodes", nullptr, "Int", 8, 2},
                   snapshot.contactLines);
      out.geometry({"contacts/line_points", nullptr, "Float", 8, 3}, 2 * snapshot.contactLines);
      for (const Field& field : lineFields) out.attribute(field, snapshot.contactLines, "Cell");
      out.end();
    }
    out.xml += "      </Grid>\n";
  }
  out.xml +=
      "    </Grid>\n"
      "  </Domain>\n"
      "</Xdmf>\n";
  return out.xml;
}

}  // namespace

void writeXdmf(const std::string& xdmfPath, const std::string& h5FileName, const XdmfWalls& walls,
               const std::vector<XdmfSnapshot>& snapshots) {
  const std::string xml = document(h5FileName, walls, snapshots);
  const std::string temporary = xdmfPath + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out)
      throw std::runtime_error("XDMF file '" + xdmfPath + "': cannot create '" + temporary +
                               "': " + std::strerror(errno));
    out.write(xml.data(), static_cast<std::streamsize>(xml.size()));
    out.close();
    if (!out) {
      std::remove(temporary.c_str());
      throw std::runtime_error("XDMF file '" + xdmfPath + "': cannot write '" + temporary + "'");
    }
  }
  // rename replaces the old file in one step: a reader sees the old description or the new, never half.
  if (std::rename(temporary.c_str(), xdmfPath.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temporary.c_str());
    throw std::runtime_error("XDMF file '" + xdmfPath + "': cannot rename '" + temporary + "' to it: " + reason);
  }
}

}  // namespace silodem::io
