#include "sim/scene.h"

#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace hm::sim {
namespace {

// A 64-bit integer hash (SplitMix64 finaliser): procedural textures must be pure functions of
// the position so that every ray, in any thread, sees the same wall.
uint64_t Mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double Hash01(long long i, long long j, long long k) {
  uint64_t h = Mix(uint64_t(i) * 73856093ULL ^ Mix(uint64_t(j) * 19349663ULL ^ Mix(uint64_t(k))));
  return double(h >> 11) * (1.0 / 9007199254740992.0);
}

std::vector<Material> DefaultMaterials() {
  auto m = [](const char* name, Eigen::Vector3d albedo, double nir) {
    Material x;
    x.name = name;
    x.albedo = albedo;
    x.nir = nir;
    return x;
  };
  std::vector<Material> v;
  Material paint = m("wall_paint", {0.80, 0.78, 0.72}, 0.70);
  paint.texture = 3;
  paint.texture_m = 0.05;
  paint.nir_contrast = 0.3;
  v.push_back(paint);
  Material tile = m("floor_tile", {0.62, 0.60, 0.55}, 0.45);
  tile.texture = 1;
  tile.texture_m = 0.6;
  tile.nir_contrast = 0.6;  // dark grout/tiles are also darker at 905 nm
  v.push_back(tile);
  v.push_back(m("ceiling", {0.90, 0.90, 0.90}, 0.80));
  Material poster = m("poster", {0.7, 0.7, 0.7}, 0.50);
  poster.texture = 2;
  poster.texture_m = 0.12;
  poster.nir_contrast = 0.0;  // printed inks are nearly uniform at 905 nm: texture the LiDAR misses
  v.push_back(poster);
  v.push_back(m("black_fabric", {0.04, 0.04, 0.05}, 0.75));  // black dye, bright in NIR
  Material retro = m("retro_sticker", {0.85, 0.85, 0.80}, 0.9);
  retro.retro = true;
  v.push_back(retro);
  Material glossy = m("glossy_panel", {0.20, 0.22, 0.26}, 0.06);
  glossy.dropout = 0.6;  // specular: most of the beam goes elsewhere
  v.push_back(glossy);
  v.push_back(m("wood", {0.55, 0.40, 0.25}, 0.55));
  Material concrete = m("concrete", {0.50, 0.50, 0.48}, 0.45);
  concrete.texture = 3;
  concrete.texture_m = 0.08;
  concrete.nir_contrast = 0.5;
  v.push_back(concrete);
  v.push_back(m("door", {0.35, 0.22, 0.12}, 0.40));
  v.push_back(m("rubber", {0.12, 0.12, 0.12}, 0.08));
  return v;
}

class Builder {
 public:
  explicit Builder(Scene* s) : s_(s) {}
  int Mat(const char* name) const {
    const int i = s_->MaterialIndex(name);
    if (i < 0) throw std::logic_error(std::string("scene: no material ") + name);
    return i;
  }
  int V(double x, double y, double z) {
    s_->vertices.emplace_back(x, y, z);
    return int(s_->vertices.size()) - 1;
  }
  void Tri(int a, int b, int c, int mat) {
    s_->faces.emplace_back(a, b, c);
    s_->face_material.push_back(mat);
  }
  void Quad(int a, int b, int c, int d, int mat) {
    Tri(a, b, c, mat);
    Tri(a, c, d, mat);
  }
  // Axis-aligned box, faces wound outward.
  void Box(Eigen::Vector3d lo, Eigen::Vector3d hi, int mat) {
    int p[8];
    for (int i = 0; i < 8; ++i) {
      p[i] = V(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
    }
    Quad(p[0], p[2], p[3], p[1], mat);  // z-
    Quad(p[4], p[5], p[7], p[6], mat);  // z+
    Quad(p[0], p[1], p[5], p[4], mat);  // y-
    Quad(p[2], p[6], p[7], p[3], mat);  // y+
    Quad(p[0], p[4], p[6], p[2], mat);  // x-
    Quad(p[1], p[3], p[7], p[5], mat);  // x+
  }
  // A ramp rising along +y from height 0 at y0 to h at y1.
  void Ramp(double x0, double x1, double y0, double y1, double h, int mat) {
    const int a = V(x0, y0, 0), b = V(x1, y0, 0), c = V(x1, y1, 0), d = V(x0, y1, 0);
    const int e = V(x1, y1, h), f = V(x0, y1, h);
    Quad(a, b, e, f, mat);  // slope
    Quad(d, c, e, f, mat);  // back face (vertical)
    Tri(a, f, d, mat);      // sides
    Tri(b, c, e, mat);
  }
  // A wall along x at y ∈ [ylo, yhi], x ∈ [xlo, xhi], with door openings centred at doors.
  void WallX(double ylo, double yhi, double xlo, double xhi, const std::vector<double>& doors,
             const SceneOptions& o) {
    const int paint = Mat("wall_paint");
    double x = xlo;
    for (double dx : doors) {
      const double a = dx - 0.5 * o.door_width_m, b = dx + 0.5 * o.door_width_m;
      if (a > x) Box({x, ylo, 0}, {a, yhi, o.height_m}, paint);
      Box({a, ylo, o.door_height_m}, {b, yhi, o.height_m}, paint);  // lintel
      x = b;
    }
    if (xhi > x) Box({x, ylo, 0}, {xhi, yhi, o.height_m}, paint);
  }
  void WallY(double xlo, double xhi, double ylo, double yhi, const SceneOptions& o) {
    Box({xlo, ylo, 0}, {xhi, yhi, o.height_m}, Mat("wall_paint"));
  }

  // Furniture and surface patches of one room. Everything stays within 0.9 m of the walls
  // except the column at the centre, so that a path inset 1.3 m from the walls is free.
  void Furnish(const Room& r, const SceneOptions& o) {
    const double xm = 0.5 * (r.x0 + r.x1), ym = 0.5 * (r.y0 + r.y1);
    const double far = r.inward > 0 ? r.y1 : r.y0;  // wall opposite the door
    const double s = r.inward > 0 ? -1 : 1;         // from the far wall into the room
    auto span = [](double a, double b) { return std::make_pair(std::min(a, b), std::max(a, b)); };
    auto [cy0, cy1] = span(far, far + s * 0.45);
    Box({r.x0 + 0.3, cy0, 0}, {r.x0 + 1.3, cy1, 1.8}, Mat("wood"));  // cabinet
    auto [ty0, ty1] = span(far, far + s * 0.8);
    Box({r.x1 - 1.4, ty0, 0.70}, {r.x1 - 0.2, ty1, 0.75}, Mat("wood"));  // table top
    Box({r.x1 - 1.35, ty0 + 0.05, 0}, {r.x1 - 1.30, ty1 - 0.05, 0.70}, Mat("wood"));
    Box({r.x1 - 0.30, ty0 + 0.05, 0}, {r.x1 - 0.25, ty1 - 0.05, 0.70}, Mat("wood"));
    Box({xm - 0.2, ym - 0.2, 0}, {xm + 0.2, ym + 0.2, o.height_m}, Mat("concrete"));  // column
    Ramp(r.x0 + 0.05, r.x0 + 0.85, ym - 1.0, ym + 1.0, 0.3, Mat("rubber"));
    Box({r.x1 - 0.9, ym - 1.0, 0}, {r.x1 - 0.05, ym + 0.8, 0.8}, Mat("black_fabric"));  // sofa
    // Wall patches, 1 cm proud of the paint so that the two never z-fight.
    // Posters are texture the LiDAR does not see (flat NIR); scene.posters thins them out.
    if (o.posters >= 1) Box({r.x0, ym - 0.6, 1.0}, {r.x0 + 0.01, ym + 0.6, 2.0}, Mat("poster"));
    auto [py0, py1] = span(far, far + s * 0.01);
    if (o.posters >= 2) Box({xm - 0.9, py0, 1.2}, {xm + 0.3, py1, 2.2}, Mat("poster"));
    Box({xm + 0.6, py0 - 0.005 * s, 1.4}, {xm + 0.8, py1 - 0.005 * s, 1.6}, Mat("retro_sticker"));
    Box({r.x1 - 0.01, ym - 0.5, 1.2}, {r.x1, ym + 0.5, 2.0}, Mat("glossy_panel"));
    Box({xm - 0.21, ym - 0.1, 1.4}, {xm - 0.2, ym + 0.1, 1.6}, Mat("retro_sticker"));  // on column
  }

 private:
  Scene* s_;
};

}  // namespace

int Scene::MaterialIndex(const std::string& name) const {
  for (size_t i = 0; i < materials.size(); ++i) {
    if (materials[i].name == name) return int(i);
  }
  return -1;
}

Eigen::Vector3d Scene::FaceNormal(int f) const {
  const Eigen::Vector3i& t = faces[f];
  return (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).normalized();
}

namespace {
// Texture luminance factor in [0, 1] and, for posters, a colour.
double TextureFactor(const Material& m, const Eigen::Vector3d& q, Eigen::Vector3d* tint) {
  *tint = Eigen::Vector3d::Ones();
  const double s = m.texture_m;
  switch (m.texture) {
    case 1: {  // checker tiles with 1 cm dark grout
      const long long i = std::floor(q.x() / s), j = std::floor(q.y() / s);
      const double fx = q.x() / s - i, fy = q.y() / s - j;
      if (fx < 0.02 || fy < 0.02) return 0.15;
      return ((i + j) & 1) ? 1.0 : 0.45;
    }
    case 2: {  // poster: coloured blocks along the wall and up
      static const double kPalette[5][3] = {{0.9, 0.2, 0.15},
                                            {0.15, 0.3, 0.85},
                                            {0.95, 0.85, 0.2},
                                            {0.1, 0.1, 0.1},
                                            {0.95, 0.95, 0.95}};
      const long long i = std::floor((q.x() + q.y()) / s), j = std::floor(q.z() / (1.7 * s));
      const int k = int(Mix(uint64_t(i * 31 + j)) % 5);
      *tint = Eigen::Vector3d(kPalette[k][0], kPalette[k][1], kPalette[k][2]) / 0.7;
      return (kPalette[k][0] + kPalette[k][1] + kPalette[k][2]) / 3.0;
    }
    case 3: {  // speckle: cell noise
      const double h = Hash01(std::floor(q.x() / s), std::floor(q.y() / s), std::floor(q.z() / s));
      return 0.8 + 0.2 * h;
    }
    default:
      return 1.0;
  }
}
}  // namespace

Eigen::Vector3d Scene::Albedo(int face, const Eigen::Vector3d& p) const {
  const Material& m = materials[face_material[face]];
  Eigen::Vector3d tint;
  const double f = TextureFactor(m, texture_from_frame * p, &tint);
  if (m.texture == 2) return (m.albedo.cwiseProduct(tint)).cwiseMin(1.0);
  return m.albedo * f;
}

double Scene::Nir(int face, const Eigen::Vector3d& p) const {
  const Material& m = materials[face_material[face]];
  Eigen::Vector3d tint;
  const double f = TextureFactor(m, texture_from_frame * p, &tint);
  return m.nir * (1.0 - m.nir_contrast * (1.0 - f));
}

void Scene::Transform(const Eigen::Isometry3d& new_from_old) {
  for (auto& v : vertices) v = new_from_old * v;
  for (auto& l : lights) l = new_from_old * l;
  texture_from_frame = texture_from_frame * new_from_old.inverse();
}

Scene BuildScene(const SceneOptions& o) {
  if (o.door_width_m >= o.room_width_m - 2.0 || o.door_height_m >= o.height_m) {
    throw std::invalid_argument("scene: door does not fit the room (width or height)");
  }
  if (o.room_width_m < 4.0 || o.room_depth_m < 4.0) {
    throw std::invalid_argument("scene: rooms must be at least 4 m × 4 m (robot loop + furniture)");
  }
  Scene s;
  s.materials = DefaultMaterials();
  s.height_m = o.height_m;
  Builder b(&s);
  const double t = o.wall_thickness_m, W = o.room_width_m, D = o.room_depth_m, H = o.height_m;
  double xmin, xmax, ymin, ymax;  // interior extent
  if (o.rooms_per_side == 0) {
    xmin = 0, xmax = W, ymin = 0, ymax = D;
    Room r{0, 0, W, D, 0.5 * W, 0, 1};
    s.rooms.push_back(r);
    b.WallX(-t, 0, -t, W + t, {}, o);
    b.WallX(D, D + t, -t, W + t, {}, o);
    b.WallY(-t, 0, 0, D, o);
    b.WallY(W, W + t, 0, D, o);
    // A closed door as a panel on the wall.
    b.Box({0.5 * W - 0.5, 0, 0}, {0.5 * W + 0.5, 0.04, o.door_height_m}, b.Mat("door"));
  } else {
    const int n = o.rooms_per_side;
    const double C = o.corridor_width_m, L = n * (W + t) - t;
    xmin = 0, xmax = L, ymin = -t - D, ymax = C + t + D;
    s.corridor_x0 = 0, s.corridor_x1 = L, s.corridor_y0 = 0, s.corridor_y1 = C;
    std::vector<double> doors;
    for (int i = 0; i < n; ++i) {
      const double x0 = i * (W + t);
      doors.push_back(x0 + 0.5 * W);
      s.rooms.push_back(Room{x0, -t - D, x0 + W, -t, x0 + 0.5 * W, -t, -1});
      s.rooms.push_back(Room{x0, C + t, x0 + W, C + t + D, x0 + 0.5 * W, C + t, 1});
      if (i + 1 < n) {
        b.WallY(x0 + W, x0 + W + t, ymin, -t, o);
        b.WallY(x0 + W, x0 + W + t, C + t, ymax, o);
        // Pilasters in the corridor where the room walls meet it.
        b.Box({x0 + W - 0.1, 0, 0}, {x0 + W + t + 0.1, 0.25, H}, b.Mat("concrete"));
        b.Box({x0 + W - 0.1, C - 0.25, 0}, {x0 + W + t + 0.1, C, H}, b.Mat("concrete"));
      }
    }
    b.WallX(-t, 0, 0, L, doors, o);
    b.WallX(C, C + t, 0, L, doors, o);
    b.WallX(ymin - t, ymin, -t, L + t, {}, o);
    b.WallX(ymax, ymax + t, -t, L + t, {}, o);
    b.WallY(-t, 0, ymin, ymax, o);
    b.WallY(L, L + t, ymin, ymax, o);
    for (double x = 2.0; x < L; x += 4.0) s.lights.emplace_back(x, 0.5 * C, H - 0.05);
    // Open door leaves, hinged at the opening's edge, standing into the room.
    for (const Room& r : s.rooms) {
      const double hx = r.door_x + 0.5 * o.door_width_m;
      const double y0 = r.inward > 0 ? r.y0 : r.y1 - 0.9, y1 = r.inward > 0 ? r.y0 + 0.9 : r.y1;
      b.Box({hx, y0, 0.01}, {hx + 0.04, y1, o.door_height_m - 0.01}, b.Mat("door"));
    }
  }
  for (const Room& r : s.rooms) {
    if (o.furniture) b.Furnish(r, o);
    s.lights.emplace_back(0.5 * (r.x0 + r.x1), 0.5 * (r.y0 + r.y1), H - 0.05);
  }
  // Floor and ceiling over the whole footprint (walls stand on the floor).
  const int tile = b.Mat("floor_tile"), ceil = b.Mat("ceiling");
  const int f0 = b.V(xmin - t, ymin - t, 0), f1 = b.V(xmax + t, ymin - t, 0);
  const int f2 = b.V(xmax + t, ymax + t, 0), f3 = b.V(xmin - t, ymax + t, 0);
  b.Quad(f0, f1, f2, f3, tile);
  const int c0 = b.V(xmin - t, ymin - t, H), c1 = b.V(xmax + t, ymin - t, H);
  const int c2 = b.V(xmax + t, ymax + t, H), c3 = b.V(xmin - t, ymax + t, H);
  b.Quad(c0, c3, c2, c1, ceil);
  return s;
}

}  // namespace hm::sim
