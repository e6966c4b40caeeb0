#include "sim_bridge/core/floor_plan.h"

#include <png.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "components/common/core/config.h"
#include "components/common/core/errors.h"
#include "components/common/core/process_info.h"

namespace ralc::sim {

using common::InputError;
namespace fs = std::filesystem;

int FloorPlan::Col(double x) const { return static_cast<int>(std::floor((x - origin_x) / resolution_m)); }
int FloorPlan::Row(double y) const { return static_cast<int>(std::floor((y - origin_y) / resolution_m)); }

std::size_t FloorPlan::CountCells(Cell c) const {
  std::size_t n = 0;
  for (const Cell x : cells) n += x == c ? 1 : 0;
  return n;
}

Cell ClassifyPixel(std::uint8_t grey, const MapServerSemantics& s) {
  const double p = s.negate ? grey / 255.0 : (255.0 - grey) / 255.0;
  if (p > s.occupied_thresh) return Cell::kOccupied;
  if (p < s.free_thresh) return Cell::kFree;
  return Cell::kUnknown;
}

namespace {

// Reads the next whitespace-separated header token of a PGM, skipping '#' comments.
std::string PgmToken(std::istream& in) {
  std::string tok;
  while (in) {
    const int c = in.get();
    if (c == EOF) break;
    if (c == '#') {
      std::string comment;
      std::getline(in, comment);
      if (!tok.empty()) break;
      continue;
    }
    if (std::isspace(c)) {
      if (!tok.empty()) break;
      continue;
    }
    tok.push_back(static_cast<char>(c));
  }
  return tok;
}

int PgmInt(std::istream& in, const std::string& path, const char* what) {
  const std::string tok = PgmToken(in);
  try {
    std::size_t used = 0;
    const int v = std::stoi(tok, &used);
    if (used == tok.size() && v > 0) return v;
  } catch (const std::exception&) {
  }
  throw InputError(path, "", std::string("malformed PGM header: bad ") + what + " '" + tok + "'");
}

}  // namespace

GreyImage DecodePgm(const std::string& bytes, const std::string& path) {
  std::istringstream in(bytes);
  const std::string magic = PgmToken(in);
  if (magic != "P5" && magic != "P2") throw InputError(path, "", "not a PGM image (magic '" + magic + "')");
  GreyImage img;
  img.width = PgmInt(in, path, "width");
  img.height = PgmInt(in, path, "height");
  const int maxval = PgmInt(in, path, "maxval");
  if (maxval > 65535) throw InputError(path, "", "malformed PGM header: maxval > 65535");
  if (static_cast<long long>(img.width) * img.height > 400'000'000LL) {
    throw InputError(path, "",
                     "image too large (" + std::to_string(img.width) + "x" + std::to_string(img.height) + ")");
  }
  const std::size_t n = static_cast<std::size_t>(img.width) * img.height;
  const std::size_t bpp = maxval > 255 ? 2 : 1;
  // Checked before anything is allocated: a header alone must not make us reserve what the file lacks.
  // P5 stores bpp bytes per pixel; P2 at least two characters ("0 ").
  const std::size_t left = in.tellg() < 0 ? 0 : bytes.size() - static_cast<std::size_t>(in.tellg());
  if (magic == "P5" ? left < n * bpp : left < 2 * n - 1) {
    throw InputError(path, "",
                     std::string("truncated PGM: ") + std::to_string(img.width) + "x" + std::to_string(img.height) +
                         " pixels in " + std::to_string(left) + " bytes");
  }
  img.pixels.resize(n);
  auto scale = [&](int v) { return static_cast<std::uint8_t>(std::lround(255.0 * std::min(v, maxval) / maxval)); };
  if (magic == "P5") {
    const auto* raw = reinterpret_cast<const unsigned char*>(bytes.data()) + (bytes.size() - left);
    for (std::size_t i = 0; i < n; ++i) {
      const int v = bpp == 1 ? raw[i] : (raw[2 * i] << 8) | raw[2 * i + 1];
      img.pixels[i] = scale(v);
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      int v = -1;
      if (!(in >> v) || v < 0) throw InputError(path, "", "truncated or malformed P2 pixel data");
      img.pixels[i] = scale(v);
    }
  }
  return img;
}

GreyImage DecodePng(const std::string& bytes, const std::string& path) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_memory(&image, bytes.data(), bytes.size()) == 0) {
    throw InputError(path, "", std::string("cannot read PNG: ") + image.message);
  }
  if (static_cast<unsigned long long>(image.width) * image.height > 400'000'000ULL) {
    png_image_free(&image);
    throw InputError(path, "",
                     "image too large (" + std::to_string(image.width) + "x" + std::to_string(image.height) + ")");
  }
  image.format = PNG_FORMAT_GA;  // grey + alpha
  std::vector<std::uint8_t> ga(PNG_IMAGE_SIZE(image));
  if (png_image_finish_read(&image, nullptr, ga.data(), 0, nullptr) == 0) {
    const std::string msg = image.message;
    png_image_free(&image);
    throw InputError(path, "", "cannot decode PNG: " + msg);
  }
  GreyImage img;
  img.width = static_cast<int>(image.width);
  img.height = static_cast<int>(image.height);
  img.pixels.resize(static_cast<std::size_t>(img.width) * img.height);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) {
    img.pixels[i] = ga[2 * i + 1] == 0 ? 205 : ga[2 * i];
  }
  png_image_free(&image);
  return img;
}

namespace {

std::string ReadWholeFile(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", std::string("cannot open ") + what);
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, "", std::string("cannot read ") + what);
  return ss.str();
}

bool HasExtension(const std::string& path, const std::string& ext) {
  std::string e = fs::path(path).extension().string();
  for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e == ext;
}

template <class T>
T Scalar(const YAML::Node& root, const std::string& key, const std::string& path) {
  const YAML::Node n = root[key];
  if (!n) throw InputError(path, key, "missing");
  return common::config::ReadValue<T>(n, path, key);
}

}  // namespace

GreyImage ReadImage(const std::string& path) {
  if (!fs::is_regular_file(path)) throw InputError(path, "", "image file not found");
  const std::string bytes = ReadWholeFile(path, "image");
  if (HasExtension(path, ".png")) return DecodePng(bytes, path);
  return DecodePgm(bytes, path);
}

FloorPlan LoadMapServer(const std::string& yaml_path) {
  return MapServerFromYaml(common::config::LoadYamlFile(yaml_path), yaml_path, ReadImage);
}

FloorPlan MapServerFromYaml(const YAML::Node& root, const std::string& yaml_path, const ImageReader& read_image) {
  if (!root.IsMap()) throw InputError(yaml_path, "", "expected a map_server YAML map");
  static const char* const kKnown[] = {"image",           "resolution",  "origin", "negate",
                                       "occupied_thresh", "free_thresh", "mode"};
  for (const auto& kv : root) {
    const std::string k = common::config::KeyText(kv.first, yaml_path, "");
    bool known = false;
    for (const char* x : kKnown) known = known || k == x;
    if (!known) throw InputError(yaml_path, k, "unknown key");
  }
  FloorPlan plan;
  plan.source = yaml_path;
  plan.name = fs::path(yaml_path).stem().string();
  const std::string image = Scalar<std::string>(root, "image", yaml_path);
  plan.resolution_m = Scalar<double>(root, "resolution", yaml_path);
  if (!(plan.resolution_m > 0)) throw InputError(yaml_path, "resolution", "must be > 0");
  const std::vector<double> origin = Scalar<std::vector<double>>(root, "origin", yaml_path);
  if (origin.size() != 3) throw InputError(yaml_path, "origin", "expected [x, y, yaw]");
  plan.origin_x = origin[0];
  plan.origin_y = origin[1];
  plan.origin_yaw = origin[2];
  if (std::abs(plan.origin_yaw) > 1e-9)
    throw InputError(yaml_path, "origin", "a rotated origin (yaw != 0) is not supported");
  MapServerSemantics sem;
  if (root["negate"]) sem.negate = Scalar<int>(root, "negate", yaml_path) != 0;
  if (root["occupied_thresh"]) sem.occupied_thresh = Scalar<double>(root, "occupied_thresh", yaml_path);
  if (root["free_thresh"]) sem.free_thresh = Scalar<double>(root, "free_thresh", yaml_path);
  if (!(sem.free_thresh >= 0 && sem.occupied_thresh <= 1 && sem.free_thresh < sem.occupied_thresh)) {
    throw InputError(yaml_path, "free_thresh", "need 0 <= free_thresh < occupied_thresh <= 1");
  }
  if (root["mode"] && Scalar<std::string>(root, "mode", yaml_path) != "trinary") {
    throw InputError(yaml_path, "mode", "only 'trinary' is supported");
  }
  const std::string image_path = (fs::path(yaml_path).parent_path() / image).string();
  GreyImage img;
  try {
    img = read_image(image_path);
  } catch (const InputError& e) {
    throw InputError(yaml_path, "image", e.what());
  }
  plan.width = img.width;
  plan.height = img.height;
  plan.cells.resize(img.pixels.size());
  for (int r = 0; r < img.height; ++r) {
    // Image row 0 is the top (highest y); plan row 0 is the bottom.
    const int plan_row = img.height - 1 - r;
    for (int c = 0; c < img.width; ++c) {
      plan.cells[static_cast<std::size_t>(plan_row) * img.width + c] =
          ClassifyPixel(img.pixels[static_cast<std::size_t>(r) * img.width + c], sem);
    }
  }
  ValidatePlan(plan);
  return plan;
}

FloorPlan LoadHouseExpo(const std::string& json_path, double resolution_m) {
  return ParseHouseExpo(ReadWholeFile(json_path, "file"), json_path, resolution_m);
}

FloorPlan ParseHouseExpo(const std::string& json_text, const std::string& json_path, double resolution_m) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(json_path, "", std::string("malformed JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("verts")) throw InputError(json_path, "verts", "missing");
  const auto& verts = j["verts"];
  if (!verts.is_array() || verts.size() < 3) throw InputError(json_path, "verts", "expected a polygon of >= 3 points");
  std::vector<std::pair<double, double>> poly;
  double min_x = 1e18, min_y = 1e18, max_x = -1e18, max_y = -1e18;
  for (std::size_t i = 0; i < verts.size(); ++i) {
    const auto& v = verts[i];
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
      throw InputError(json_path, "verts[" + std::to_string(i) + "]", "expected [x, y] in metres");
    }
    const double x = v[0].get<double>(), y = v[1].get<double>();
    if (!std::isfinite(x) || !std::isfinite(y))
      throw InputError(json_path, "verts[" + std::to_string(i) + "]", "not finite");
    poly.emplace_back(x, y);
    min_x = std::min(min_x, x);
    min_y = std::min(min_y, y);
    max_x = std::max(max_x, x);
    max_y = std::max(max_y, y);
  }
  if (!(resolution_m > 0) || !std::isfinite(resolution_m))
    throw InputError(json_path, "", "resolution must be finite and > 0");
  FloorPlan plan;
  plan.source = json_path;
  plan.name =
      j.contains("id") && j["id"].is_string() ? j["id"].get<std::string>() : fs::path(json_path).stem().string();
  plan.resolution_m = resolution_m;
  const double margin = 0.5;
  plan.origin_x = std::floor((min_x - margin) / resolution_m) * resolution_m;
  plan.origin_y = std::floor((min_y - margin) / resolution_m) * resolution_m;
  // In doubles first: a polygon kilometres wide must not overflow the int sizes.
  const double w = std::ceil((max_x + margin - plan.origin_x) / resolution_m);
  const double h = std::ceil((max_y + margin - plan.origin_y) / resolution_m);
  if (!(w * h <= 400'000'000.0)) throw InputError(json_path, "verts", "plan too large");
  plan.width = static_cast<int>(w);
  plan.height = static_cast<int>(h);
  plan.cells.assign(static_cast<std::size_t>(plan.width) * plan.height, Cell::kOccupied);
  // Scanline fill (even-odd) at each row's cell centres.
  std::vector<double> xs;
  for (int r = 0; r < plan.height; ++r) {
    const double y = plan.CellY(r);
    xs.clear();
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const auto& [x1, y1] = poly[i];
      const auto& [x2, y2] = poly[(i + 1) % poly.size()];
      if ((y1 <= y && y < y2) || (y2 <= y && y < y1)) xs.push_back(x1 + (y - y1) * (x2 - x1) / (y2 - y1));
    }
    std::sort(xs.begin(), xs.end());
    for (std::size_t k = 0; k + 1 < xs.size(); k += 2) {
      const int c0 = std::max(0, static_cast<int>(std::ceil((xs[k] - plan.origin_x) / resolution_m - 0.5)));
      const int c1 =
          std::min(plan.width - 1, static_cast<int>(std::floor((xs[k + 1] - plan.origin_x) / resolution_m - 0.5)));
      for (int c = c0; c <= c1; ++c) plan.cells[static_cast<std::size_t>(r) * plan.width + c] = Cell::kFree;
    }
  }
  ValidatePlan(plan);
  return plan;
}

grid::OccupancyGrid ToOccupancyGrid(const FloorPlan& plan) {
  grid::OccupancyGrid g;
  g.resolution_m = plan.resolution_m;
  g.width = plan.width;
  g.height = plan.height;
  g.origin_x = plan.origin_x;
  g.origin_y = plan.origin_y;
  g.data.resize(plan.cells.size());
  for (std::size_t i = 0; i < plan.cells.size(); ++i) {
    g.data[i] = plan.cells[i] == Cell::kFree ? 0 : (plan.cells[i] == Cell::kOccupied ? 100 : -1);
  }
  return g;
}

std::vector<std::string> BuiltinPlans() { return {"home", "office", "two_rooms"}; }

std::string DefaultPlansDir() {
  if (const char* d = std::getenv("RALC_PLANS_DIR"); d != nullptr && *d != '\0') return d;
  const std::string installed = common::ExecutableDir() + "/../share/ralc/plans";
  if (fs::is_directory(installed)) return fs::weakly_canonical(installed).string();
  return RALC_SOURCE_PLANS_DIR;
}

FloorPlan LoadPlan(const std::string& name_or_file, const std::string& plans_dir) {
  for (const auto& b : BuiltinPlans()) {
    if (name_or_file == b) {
      FloorPlan p = LoadMapServer(plans_dir + "/" + b + ".yaml");
      p.name = b;
      return p;
    }
  }
  if (HasExtension(name_or_file, ".json")) return LoadHouseExpo(name_or_file);
  if (HasExtension(name_or_file, ".yaml") || HasExtension(name_or_file, ".yml")) return LoadMapServer(name_or_file);
  std::string names;
  for (const auto& b : BuiltinPlans()) names += (names.empty() ? "" : ", ") + b;
  throw InputError(name_or_file, "",
                   "not a built-in plan (" + names + ") nor a .yaml (map_server) or .json (HouseExpo) file");
}

void ValidatePlan(const FloorPlan& plan) {
  if (plan.width <= 0 || plan.height <= 0) throw InputError(plan.source, "", "empty plan");
  if (plan.CountCells(Cell::kFree) == 0) throw InputError(plan.source, "", "the plan has no free cell");
}

}  // namespace ralc::sim
