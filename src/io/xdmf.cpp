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

// One snapshot dataset as XDMF sees it; the types match what OutputFile writes (docs/output-format.md).
struct Field {
  const char* name;
  const char* attributeType;  // nullptr: the geometry
  const char* numberType;
  int precision;  // bytes
  int components;
};
constexpr Field fields[] = {
    {"position", nullptr, "Float", 8, 3},
    {"velocity", "Vector", "Float", 8, 3},
    {"angular_velocity", "Vector", "Float", 8, 3},
    {"radius", "Scalar", "Float", 8, 1},
    {"id", "Scalar", "UInt", 8, 1},
    {"material", "Scalar", "Int", 4, 1},
};
constexpr Field vertexField = {"vertex", nullptr, "Int", 8, 1};  // each row's index: the vertex cells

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

void appendDataItem(std::string& xml, const Field& field, std::uint64_t count, const std::string& h5FileName,
                    const std::string& group, const char* indent) {
  xml += indent;
  xml += "<DataItem Dimensions=\"" + std::to_string(count) + (field.components > 1 ? " 3" : "") + "\" NumberType=\"" +
         field.numberType + "\" Precision=\"" + std::to_string(field.precision) + "\" Format=\"HDF\">" +
         escaped(h5FileName + ":" + group + "/" + field.name) + "</DataItem>\n";
}

std::string document(const std::string& h5FileName, const std::vector<XdmfSnapshot>& snapshots) {
  std::string xml =
      "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
      "<Xdmf xmlns:xi=\"http://www.w3.org/2001/XInclude\" Version=\"3.0\">\n"
      "  <Domain>\n"
      "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const XdmfSnapshot& snapshot : snapshots) {
    if (snapshot.count == 0) continue;  // see the header: no zero-size DataItems
    std::string group = snapshot.group;
    while (group.size() > 1 && group.back() == '/') group.pop_back();
    const std::string name = group.substr(group.find_last_of('/') + 1);
    const std::string count = std::to_string(snapshot.count);
    xml += "      <Grid Name=\"" + escaped(name) + "\" GridType=\"Uniform\">\n";
    xml += "        <Time Value=\"" + exact(snapshot.time) + "\"/>\n";
    // Explicit connectivity: without it ParaView makes points but no cells, and draws nothing.
    xml += "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + count + "\" NodesPerElement=\"1\">\n";
    appendDataItem(xml, vertexField, snapshot.count, h5FileName, group, "          ");
    xml += "        </Topology>\n";
    for (const Field& field : fields) {
      if (field.attributeType == nullptr) {
        xml += "        <Geometry GeometryType=\"XYZ\">\n";
        appendDataItem(xml, field, snapshot.count, h5FileName, group, "          ");
        xml += "        </Geometry>\n";
      } else {
        xml += std::string("        <Attribute Name=\"") + field.name + "\" AttributeType=\"" + field.attributeType +
               "\" Center=\"Node\">\n";
        appendDataItem(xml, field, snapshot.count, h5FileName, group, "          ");
        xml += "        </Attribute>\n";
      }
    }
    xml += "      </Grid>\n";
  }
  xml +=
      "    </Grid>\n"
      "  </Domain>\n"
      "</Xdmf>\n";
  return xml;
}

}  // namespace

void writeXdmf(const std::string& xdmfPath, const std::string& h5FileName, const std::vector<XdmfSnapshot>& snapshots) {
  const std::string xml = document(h5FileName, snapshots);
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
