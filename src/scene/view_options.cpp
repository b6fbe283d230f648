#include "silodem/scene/view_options.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <functional>

#include "format.hpp"
#include "toml_reader.hpp"

namespace silodem::scene {
namespace {

using detail::formatNumber;
using render::ViewOptions;

std::string trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t");
  return std::string(text.substr(first, last - first + 1));
}

// Numbers separated by commas (or 'x' for sizes); nullopt when the text is not exactly that.
std::optional<std::vector<double>> numbers(std::string_view text, std::size_t count) {
  std::vector<double> values;
  std::string rest(text);
  for (char& c : rest)
    if (c == 'x' || c == 'X' || c == '[' || c == ']') c = c == '[' || c == ']' ? ' ' : ',';
  std::size_t begin = 0;
  while (begin <= rest.size()) {
    const std::size_t end = std::min(rest.find(',', begin), rest.size());
    const std::string item = trim(std::string_view(rest).substr(begin, end - begin));
    if (item.empty()) return std::nullopt;
    char* stop = nullptr;
    const double value = std::strtod(item.c_str(), &stop);
    if (stop != item.c_str() + item.size() || !std::isfinite(value)) return std::nullopt;
    values.push_back(value);
    begin = end + 1;
  }
  if (values.size() != count) return std::nullopt;
  return values;
}

struct Entry {
  ViewOptionInfo info;
  // Returns a problem, or empty when the value was taken.
  std::function<std::string(ViewOptions&, const std::string&)> set;
};

std::string expect(std::string_view accepts) { return "must be " + std::string(accepts); }

template <class Enum>
Entry choice(std::string_view name, std::string_view accepts, std::vector<std::pair<std::string_view, Enum>> values,
             Enum ViewOptions::*member) {
  return {{name, accepts}, [values, member, accepts](ViewOptions& v, const std::string& text) -> std::string {
            for (const auto& [word, value] : values)
              if (text == word) {
                v.*member = value;
                return {};
              }
            std::vector<std::string_view> words;
            for (const auto& [word, value] : values) words.push_back(word);
            std::string message = expect(accepts);
            const std::string suggestion = detail::closestMatch(text, words);
            if (!suggestion.empty()) message += " (did you mean \"" + suggestion + "\"?)";
            return message;
          }};
}

Entry number(std::string_view name, std::string_view accepts, double low, bool lowOpen, double high,
             std::function<void(ViewOptions&, double)> store) {
  return {{name, accepts}, [=](ViewOptions& v, const std::string& text) -> std::string {
            const auto value = numbers(text, 1);
            if (!value) return expect(accepts);
            const double x = (*value)[0];
            if (lowOpen ? !(x > low) : !(x >= low)) return expect(accepts);
            if (!(x <= high)) return expect(accepts);
            store(v, x);
            return {};
          }};
}

Entry vector3(std::string_view name, std::optional<Vec3> ViewOptions::*member) {
  return {{name, "three numbers x, y, z in m (\"0.1, 0, 0.2\")"}, [member](ViewOptions& v, const std::string& text) {
            const auto value = numbers(text, 3);
            if (!value) return std::string("must be three numbers x, y, z in m (\"0.1, 0, 0.2\")");
            v.*member = Vec3((*value)[0], (*value)[1], (*value)[2]);
            return std::string();
          }};
}

// Two numbers low < high: a colour map's ends (`accepts` a literal: the info keeps a view of it).
Entry range(std::string_view name, std::string_view accepts, std::optional<std::array<double, 2>> ViewOptions::*member) {
  return {{name, accepts}, [member, accepts](ViewOptions& v, const std::string& text) {
            const auto value = numbers(text, 2);
            if (!value || !((*value)[0] < (*value)[1])) return expect(accepts);
            v.*member = std::array<double, 2>{(*value)[0], (*value)[1]};
            return std::string();
          }};
}

Entry flag(std::string_view name, bool ViewOptions::*member) {
  return {{name, "true or false", true}, [member](ViewOptions& v, const std::string& text) {
            if (text == "true" || text == "yes" || text == "on")
              v.*member = true;
            else if (text == "false" || text == "no" || text == "off")
              v.*member = false;
            else
              return std::string("must be true or false");
            return std::string();
          }};
}

const std::vector<Entry>& entries() {
  using render::CellStyle;
  using render::ColorField;
  using render::InactiveWalls;
  using render::Preset;
  using render::Projection;
  using render::WallStyle;
  static const std::vector<Entry> table = {
      choice<Preset>("camera", "\"front\", \"side\", \"top\" or \"iso\"",
                     {{"front", Preset::Front}, {"side", Preset::Side}, {"top", Preset::Top}, {"iso", Preset::Iso}},
                     &ViewOptions::preset),
      choice<Projection>("projection", "\"parallel\" or \"perspective\"",
                         {{"parallel", Projection::Parallel}, {"perspective", Projection::Perspective}},
                         &ViewOptions::projection),
      vector3("position", &ViewOptions::position),
      vector3("target", &ViewOptions::target),
      vector3("up", &ViewOptions::up),
      number("fov", "a field of view in degrees, > 0 and < 180", 0.0, true, 179.999,
             [](ViewOptions& v, double x) { v.fov = x; }),
      number("zoom", "a magnification > 0 (2 shows half as much)", 0.0, true, 1e12,
             [](ViewOptions& v, double x) { v.zoom = x; }),
      number("view_height", "the height in m that the image shows (parallel projection), > 0", 0.0, true, 1e12,
             [](ViewOptions& v, double x) { v.viewHeight = x; }),
      {{"size", "width and height in pixels, 16 to 16384 each (\"1920x1080\")"},
       [](ViewOptions& v, const std::string& text) {
         const auto value = numbers(text, 2);
         const std::string problem = "must be width and height in pixels, 16 to 16384 each (\"1920x1080\")";
         if (!value) return problem;
         for (double x : *value)
           if (x < 16 || x > 16384 || x != std::floor(x)) return problem;
         v.width = static_cast<int>((*value)[0]);
         v.height = static_cast<int>((*value)[1]);
         return std::string();
       }},
      choice<ColorField>("color", "\"speed\", \"radius\", \"material\", \"id\", \"rank\", \"contacts\" or \"grey\"",
                         {{"speed", ColorField::Speed},
                          {"radius", ColorField::Radius},
                          {"material", ColorField::Material},
                          {"id", ColorField::Id},
                          {"rank", ColorField::Rank},
                          {"contacts", ColorField::Contacts},
                          {"grey", ColorField::Grey},
                          {"gray", ColorField::Grey}},
                         &ViewOptions::color),
      range("range", "two numbers low, high with low < high (the colour map's ends, in the field's unit)",
            &ViewOptions::range),
      flag("particles", &ViewOptions::particles),
      flag("forces", &ViewOptions::forces),
      number("force_width", "a width in pixels > 0 and at most 100", 0.0, true, 100.0,
             [](ViewOptions& v, double x) { v.forceWidth = x; }),
      number("force_max", "a force in N > 0", 0.0, true, 1e300, [](ViewOptions& v, double x) { v.forceMax = x; }),
      choice<WallStyle>("walls", "\"combined\", \"solid\", \"wireframe\" or \"none\"",
                        {{"combined", WallStyle::Combined},
                         {"solid", WallStyle::Solid},
                         {"wireframe", WallStyle::Wireframe},
                         {"none", WallStyle::None}},
                        &ViewOptions::walls),
      choice<InactiveWalls>("inactive_walls", "\"hidden\" or \"dashed\"",
                            {{"hidden", InactiveWalls::Hidden}, {"dashed", InactiveWalls::Dashed}},
                            &ViewOptions::inactiveWalls),
      choice<render::WallColor>("color_walls", "\"plain\" or \"pressure\" (the load map's cells, from a file)",
                                {{"plain", render::WallColor::Plain}, {"pressure", render::WallColor::Pressure}},
                                &ViewOptions::wallColor),
      range("wall_range", "two numbers low, high with low < high (the walls' colour map's ends, Pa)",
            &ViewOptions::wallRange),
      choice<CellStyle>("cells", "\"none\", \"all\" or \"occupied\"",
                        {{"none", CellStyle::None}, {"all", CellStyle::All}, {"occupied", CellStyle::Occupied}},
                        &ViewOptions::cells),
      flag("domains", &ViewOptions::domains),
      {{"clip", "a box x0, y0, z0, x1, y1, z1 in m with x0 < x1, y0 < y1, z0 < z1"},
       [](ViewOptions& v, const std::string& text) {
         const auto value = numbers(text, 6);
         if (!value) return std::string("must be a box x0, y0, z0, x1, y1, z1 in m (six numbers)");
         const auto& x = *value;
         render::Box box{Vec3(x[0], x[1], x[2]), Vec3(x[3], x[4], x[5])};
         if (!(box.min.array() < box.max.array()).all())
           return "is an empty box: its min (" + formatNumber(x[0], 6) + ", " + formatNumber(x[1], 6) + ", " +
                  formatNumber(x[2], 6) + ") must be below its max (" + formatNumber(x[3], 6) + ", " +
                  formatNumber(x[4], 6) + ", " + formatNumber(x[5], 6) + ") on every axis";
         v.clip = box;
         return std::string();
       }},
      flag("legend", &ViewOptions::legend),
  };
  return table;
}

}  // namespace

const std::vector<ViewOptionInfo>& viewOptions() {
  static const std::vector<ViewOptionInfo> infos = [] {
    std::vector<ViewOptionInfo> list;
    for (const auto& e : entries()) list.push_back(e.info);
    return list;
  }();
  return infos;
}

void applyViewOption(render::ViewOptions& view, std::string_view name, std::string_view text,
                     const SourceLocation& where, std::string_view spelled) {
  for (const auto& e : entries()) {
    if (e.info.name != name) continue;
    const std::string value = trim(text);
    const std::string problem = e.set(view, value);
    if (!problem.empty()) throw InputError(where, std::string(spelled) + " " + problem + ", got \"" + value + "\"");
    return;
  }
  std::vector<std::string_view> names;
  std::string list;
  for (const auto& e : entries()) {
    names.push_back(e.info.name);
    list += (list.empty() ? "" : ", ") + std::string(e.info.name);
  }
  std::string message = "unknown view option '" + std::string(spelled) + "'";
  const std::string suggestion = detail::closestMatch(name, names);
  if (!suggestion.empty()) message += " (did you mean '" + suggestion + "'?)";
  throw InputError(where, message + "; the view options are " + list);
}

}  // namespace silodem::scene
