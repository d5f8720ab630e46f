// VRML97 reader (ISO/IEC 14772-1), our own parser.
//
// Tokens: white space and commas separate; '#' starts a comment to the end
// of the line; strings are "..." with \" and \\ escapes; { } [ ] stand alone.
// The first line must start with "#VRML V2.0 utf8".
//
// Nodes we interpret are parsed field by field: Transform, Group, Anchor,
// Billboard, Collision (children), Switch (the chosen child), LOD (the first
// level), Shape (its geometry), IndexedFaceSet (coord, coordIndex, ccw) and
// Coordinate (point). A field value is parsed without knowing its type: a
// node (Type { }, DEF, USE), NULL, a bracketed list, or a run of numbers,
// TRUE/FALSE and strings. Every other node's body is skipped by matching
// brackets, with a notice naming its type and line; DEF names inside a
// skipped body are remembered, so that a later USE of them is skipped too.
// PROTO / EXTERNPROTO declarations and ROUTEs are skipped; instances of a
// PROTO are skipped as unknown nodes.
//
// Every point of an IndexedFaceSet's Coordinate becomes a vertex, used by a
// face or not, once per Coordinate node and transform (face sets that share
// a Coordinate under one transform share its vertices). Polygons are
// triangulated as fans; faces of fewer than 3 points are skipped.
//
// DEF registers a name once its node has been read, so a USE always refers
// to an earlier, complete node: the scene is a DAG, never a cycle. USE
// re-instantiates the node under the transform of the place of the USE.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <set>
#include <unordered_map>

#include "import/import_internal.h"
#include "util/huge_pages.h"
#include "util/read_file.h"

namespace isc::convert::detail {
namespace {

enum class Tok { Word, String, LBrace, RBrace, LBracket, RBracket, End };

struct Token {
  Tok kind = Tok::End;
  const char* b = nullptr;  // text (for strings: between the quotes, escapes kept)
  const char* e = nullptr;
  uint32_t line = 0;
  std::string text() const { return std::string(b, e); }
  bool is(const char* w) const {
    const size_t n = std::strlen(w);
    return kind == Tok::Word && size_t(e - b) == n && std::equal(b, e, w);
  }
};

class Lexer {
 public:
  Lexer(const char* b, const char* e, uint32_t line, const std::string& name) : p_(b), e_(e), line_(line), name_(name) {}

  const Token& peek() {
    if (!have_) {
      cur_ = lex();
      have_ = true;
    }
    return cur_;
  }
  Token next() {
    peek();
    have_ = false;
    return cur_;
  }
  uint32_t line() const { return line_; }

 private:
  static bool delim(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == ',' || c == '#' || c == '"' || c == '{' ||
           c == '}' || c == '[' || c == ']' || c == '\0';
  }
  Token lex() {
    for (;;) {
      while (p_ < e_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\r' || *p_ == '\n' || *p_ == ',' || *p_ == '\0')) {
        if (*p_ == '\n') ++line_;
        ++p_;
      }
      if (p_ < e_ && *p_ == '#') {
        while (p_ < e_ && *p_ != '\n') ++p_;
        continue;
      }
      break;
    }
    Token t;
    t.line = line_;
    if (p_ == e_) return t;
    const char c = *p_;
    switch (c) {
      case '{': t.kind = Tok::LBrace; break;
      case '}': t.kind = Tok::RBrace; break;
      case '[': t.kind = Tok::LBracket; break;
      case ']': t.kind = Tok::RBracket; break;
      default: break;
    }
    if (t.kind != Tok::End) {
      t.b = p_;
      t.e = ++p_;
      return t;
    }
    if (c == '"') {
      const uint32_t start = line_;
      t.kind = Tok::String;
      t.b = ++p_;
      while (p_ < e_ && *p_ != '"') {
        if (*p_ == '\\' && p_ + 1 < e_) ++p_;
        if (*p_ == '\n') ++line_;
        ++p_;
      }
      if (p_ == e_) {
        throw Error(kMeshDataError, name_ + ": line " + std::to_string(start) + ": string is not closed before the end of the file");
      }
      t.e = p_++;
      return t;
    }
    t.kind = Tok::Word;
    t.b = p_;
    while (p_ < e_ && !delim(*p_)) ++p_;
    t.e = p_;
    return t;
  }

  const char* p_;
  const char* e_;
  uint32_t line_;
  const std::string& name_;
  Token cur_;
  bool have_ = false;
};

struct VNode;
using NodePtr = std::shared_ptr<VNode>;

struct Field {
  std::string name;
  uint32_t line = 0;
  // In 2 MiB pages (util/huge_pages.h): a mesh's point and coordIndex lists run to tens of megabytes.
  isc::detail::HugeVector<double> numbers;
  isc::detail::HugeVector<std::pair<size_t, uint32_t>> number_lines;  // (first number index, its line) at each line change
  std::vector<std::string> words;                         // TRUE/FALSE, strings, other scalar words
  std::vector<NodePtr> nodes;                             // null entries for NULL
  bool bad_number = false;                                // a number-like token that does not parse
  uint32_t line_of_number(size_t i) const {
    auto it = std::upper_bound(number_lines.begin(), number_lines.end(), std::make_pair(i, UINT32_MAX));
    return it == number_lines.begin() ? line : std::prev(it)->second;
  }
};

struct VNode {
  std::string type;
  uint32_t line = 0;
  bool skipped = false;  // body not parsed
  std::vector<Field> fields;
  const Field* field(const char* name) const {
    for (const Field& f : fields)
      if (f.name == name) return &f;
    return nullptr;
  }
};

bool interpreted(const std::string& t) {
  static const std::set<std::string> s = {"Transform", "Group",  "Anchor",         "Billboard", "Collision",
                                          "Switch",    "LOD",    "Shape",          "IndexedFaceSet",
                                          "Coordinate"};
  return s.count(t) > 0;
}

// Nodes with nothing to convert: skipped with a notice, as are unknown ones.
bool known_vrml97(const std::string& t) {
  static const std::set<std::string> s = {
      "Appearance", "AudioClip", "Background", "Box", "Color", "Cone", "CoordinateInterpolator", "Cylinder",
      "CylinderSensor", "DirectionalLight", "ElevationGrid", "Extrusion", "Fog", "FontStyle", "ImageTexture",
      "IndexedLineSet", "Inline", "Material", "MovieTexture", "NavigationInfo", "Normal", "NormalInterpolator",
      "OrientationInterpolator", "PixelTexture", "PlaneSensor", "PointLight", "PointSet", "PositionInterpolator",
      "ProximitySensor", "ScalarInterpolator", "Script", "Sound", "Sphere", "SphereSensor", "SpotLight",
      "Text", "TextureCoordinate", "TextureTransform", "TimeSensor", "TouchSensor", "Viewpoint",
      "VisibilitySensor", "WorldInfo", "ColorInterpolator"};
  return s.count(t) > 0;
}

class VrmlParser {
 public:
  VrmlParser(const std::string& text, const std::string& name) : text_(text), name_(name) {}

  ImportedMesh parse() {
    const char* b = text_.data();
    const char* e = b + text_.size();
    if (e - b >= 3 && uint8_t(b[0]) == 0xEF && uint8_t(b[1]) == 0xBB && uint8_t(b[2]) == 0xBF) b += 3;
    check_header(b, e);
    Lexer lex(b, e, 1, name_);
    lex_ = &lex;
    std::vector<NodePtr> roots;
    while (lex.peek().kind != Tok::End) statement(&roots, 0, nullptr);

    ImportedMesh out;
    out.source = name_;
    out.format = "vrml";
    out_ = &out;
    MeshSink sink(&out.mesh, name_);
    sink_ = &sink;
    for (const NodePtr& n : roots) visit(n, Xform(), 0);
    if (out.mesh.triangles.empty()) notices_.add_text("the file has no IndexedFaceSet geometry");
    out.notices = notices_.lines();
    return out;
  }

 private:
  [[noreturn]] void fail(uint32_t line, const std::string& what) const {
    throw Error(kMeshDataError, name_ + ": line " + std::to_string(line) + ": " + what);
  }

  void check_header(const char* b, const char* e) {
    const char* eol = std::find(b, e, '\n');
    std::string first(b, eol);
    if (!first.empty() && first.back() == '\r') first.pop_back();
    if (first.rfind("#VRML V2.0 utf8", 0) == 0) return;
    if (first.rfind("#VRML V1.0", 0) == 0) {
      throw Error(kMeshFormatError, name_ + ": line 1: VRML 1.0 is not supported; only VRML97 files "
                                            "(first line '#VRML V2.0 utf8') can be read");
    }
    throw Error(kMeshFormatError, name_ + ": line 1: not a VRML97 file: the first line must start with "
                                          "'#VRML V2.0 utf8'");
  }

  Token expect_word(const char* what) {
    Token t = lex_->next();
    if (t.kind == Tok::End) fail(t.line, std::string("unexpected end of file: expected ") + what);
    if (t.kind != Tok::Word) fail(t.line, std::string("expected ") + what + ", found '" + t.text() + "'");
    return t;
  }

  void check_depth(int depth, uint32_t line) {
    if (depth > kMaxNestingDepth) fail(line, "nodes nested deeper than " + std::to_string(kMaxNestingDepth));
  }

  // A statement of the top level or of an MFNode list: a node, PROTO,
  // EXTERNPROTO or ROUTE. Nodes go to `out` (when given).
  void statement(std::vector<NodePtr>* out, int depth, Field* field) {
    const Token& t = lex_->peek();
    if (t.is("PROTO")) {
      lex_->next();
      const Token name = expect_word("a PROTO name");
      protos_.insert(name.text());
      skip_group(Tok::LBracket, "PROTO interface", name.line);
      skip_group(Tok::LBrace, "PROTO body", name.line);
      return;
    }
    if (t.is("EXTERNPROTO")) {
      lex_->next();
      const Token name = expect_word("an EXTERNPROTO name");
      protos_.insert(name.text());
      skip_group(Tok::LBracket, "EXTERNPROTO interface", name.line);
      if (lex_->peek().kind == Tok::LBracket) {
        skip_group(Tok::LBracket, "EXTERNPROTO url", name.line);
      } else if (lex_->next().kind != Tok::String) {
        fail(name.line, "EXTERNPROTO needs a url string");
      }
      return;
    }
    if (t.is("ROUTE")) {
      const uint32_t line = lex_->next().line;
      expect_word("the source of a ROUTE");
      if (!expect_word("TO").is("TO")) fail(line, "ROUTE needs 'TO'");
      expect_word("the destination of a ROUTE");
      return;
    }
    NodePtr n = node(depth);
    if (field) field->nodes.push_back(n);
    if (out) out->push_back(n);
  }

  // Skips a bracketed group starting with `open`, remembering DEF names in it.
  void skip_group(Tok open, const char* what, uint32_t line) {
    Token t = lex_->next();
    if (t.kind != open) fail(t.line, std::string("expected '") + (open == Tok::LBrace ? "{" : "[") + "' to start the " + what);
    skip_rest(what, line);
  }
  // After an opening bracket: to the matching closing one.
  void skip_rest(const char* what, uint32_t line) {
    size_t depth = 1;
    while (depth > 0) {
      Token t = lex_->next();
      switch (t.kind) {
        case Tok::End:
          fail(line, std::string("unexpected end of file: the ") + what + " opened here is not closed");
        case Tok::LBrace:
        case Tok::LBracket:
          ++depth;
          break;
        case Tok::RBrace:
        case Tok::RBracket:
          --depth;
          break;
        case Tok::Word:
          if (t.is("DEF")) {
            Token name = lex_->next();
            if (name.kind == Tok::Word) {
              Token type = lex_->peek();
              auto placeholder = std::make_shared<VNode>();
              placeholder->type = type.kind == Tok::Word ? type.text() : "?";
              placeholder->line = name.line;
              placeholder->skipped = true;
              defs_[name.text()] = placeholder;
            } else if (name.kind == Tok::End) {
              fail(line, std::string("unexpected end of file: the ") + what + " opened here is not closed");
            } else if (name.kind == Tok::LBrace || name.kind == Tok::LBracket) {
              ++depth;
            } else if (name.kind == Tok::RBrace || name.kind == Tok::RBracket) {
              --depth;
            }
          }
          break;
        case Tok::String:
          break;
      }
    }
  }

  NodePtr node(int depth) {
    Token t = lex_->next();
    check_depth(depth, t.line);
    if (t.kind == Tok::End) fail(t.line, "unexpected end of file: expected a node");
    if (t.kind != Tok::Word) fail(t.line, "expected a node, found '" + t.text() + "'");
    if (t.is("NULL")) return nullptr;
    if (t.is("USE")) {
      const Token name = expect_word("a name after USE");
      auto it = defs_.find(name.text());
      if (it == defs_.end()) fail(name.line, "USE " + name.text() + ": no node was DEF'd with this name before");
      return it->second;
    }
    if (t.is("DEF")) {
      const Token name = expect_word("a name after DEF");
      NodePtr n = node(depth);
      if (!n) fail(name.line, "DEF " + name.text() + " names NULL");
      defs_[name.text()] = n;
      return n;
    }
    const char c0 = *t.b;
    if ((c0 >= '0' && c0 <= '9') || c0 == '-' || c0 == '+' || c0 == '.') {
      fail(t.line, "expected a node type, found '" + t.text() + "'");
    }
    auto n = std::make_shared<VNode>();
    n->type = t.text();
    n->line = t.line;
    Token open = lex_->next();
    if (open.kind != Tok::LBrace) {
      if (open.kind == Tok::End) fail(t.line, "unexpected end of file after node type " + n->type);
      fail(open.line, "expected '{' after node type " + n->type + ", found '" + open.text() + "'");
    }
    if (!interpreted(n->type)) {
      n->skipped = true;
      std::string what = n->type + " node";
      if (protos_.count(n->type)) what = "instance of PROTO " + n->type;
      else if (!known_vrml97(n->type)) what = "unknown node type " + n->type;
      notices_.add(what, "line " + std::to_string(n->line), "skipped",
                   protos_.count(n->type) ? "instances of PROTO " + n->type
                   : known_vrml97(n->type) ? n->type + " nodes" : "nodes of unknown type " + n->type);
      skip_rest((n->type + " node").c_str(), n->line);
      return n;
    }
    // Fields up to '}'.
    for (;;) {
      const Token& f = lex_->peek();
      if (f.kind == Tok::RBrace) {
        lex_->next();
        break;
      }
      if (f.kind == Tok::End) fail(n->line, "unexpected end of file: the " + n->type + " node opened here is not closed");
      if (f.kind != Tok::Word) fail(f.line, "expected a field name of " + n->type + ", found '" + f.text() + "'");
      if (f.is("ROUTE") || f.is("PROTO") || f.is("EXTERNPROTO")) {
        statement(nullptr, depth + 1, nullptr);
        continue;
      }
      Field field;
      Token ft = lex_->next();
      field.name = ft.text();
      field.line = ft.line;
      value(&field, depth + 1);
      n->fields.push_back(std::move(field));
    }
    return n;
  }

  static bool number_like(const Token& t) {
    const char c = *t.b;
    return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.';
  }

  void scalar(Field* f, const Token& t) {
    if (t.kind == Tok::String) {
      f->words.push_back(t.text());
      return;
    }
    double v;
    if (number_like(t)) {
      if (parse_double(t.b, t.e, &v)) {
        if (f->number_lines.empty() || f->number_lines.back().second != t.line) {
          f->number_lines.emplace_back(f->numbers.size(), t.line);
        }
        f->numbers.push_back(v);
      } else {
        f->bad_number = true;
        f->words.push_back(t.text());
      }
      return;
    }
    f->words.push_back(t.text());  // TRUE, FALSE
  }

  bool scalar_token(const Token& t) {
    return t.kind == Tok::String || (t.kind == Tok::Word && (number_like(t) || t.is("TRUE") || t.is("FALSE")));
  }

  bool node_start(Lexer& lex) {
    const Token& t = lex.peek();
    return t.kind == Tok::Word && !scalar_token(t);
  }

  void value(Field* f, int depth) {
    check_depth(depth, f->line);
    const Token& t = lex_->peek();
    if (t.kind == Tok::LBracket) {
      const uint32_t open_line = lex_->next().line;
      for (;;) {
        const Token& u = lex_->peek();
        if (u.kind == Tok::RBracket) {
          lex_->next();
          return;
        }
        if (u.kind == Tok::End) fail(open_line, "unexpected end of file: the list of field " + f->name + " opened here is not closed");
        if (scalar_token(u)) {
          scalar(f, lex_->next());
        } else if (u.kind == Tok::Word) {
          statement(nullptr, depth + 1, f);
        } else {
          fail(u.line, "unexpected '" + u.text() + "' in the list of field " + f->name);
        }
      }
    }
    if (t.kind == Tok::End) fail(f->line, "unexpected end of file: field " + f->name + " has no value");
    if (t.kind == Tok::Word && !scalar_token(t)) {
      // A node (Type { }, DEF, USE, NULL) - or, for fields we do not know,
      // possibly the next field name. Types are followed by '{'.
      if (t.is("DEF") || t.is("USE") || t.is("NULL")) {
        f->nodes.push_back(node(depth));
        return;
      }
      // Peek past the word: only a node when a '{' follows.
      Lexer probe = *lex_;
      probe.next();
      if (probe.peek().kind == Tok::LBrace) {
        f->nodes.push_back(node(depth));
      }
      return;  // otherwise: a field without a scalar value (e.g. Script interface)
    }
    while (scalar_token(lex_->peek())) scalar(f, lex_->next());
  }

  // ---- interpretation --------------------------------------------------------

  std::vector<double> numbers(const VNode& n, const char* name, size_t count, std::vector<double> def) {
    const Field* f = n.field(name);
    if (!f) return def;
    if (f->bad_number || f->numbers.size() != count || !f->nodes.empty()) {
      fail(f->line, n.type + "." + name + " needs " + std::to_string(count) + " numbers");
    }
    for (double v : f->numbers)
      if (!std::isfinite(v)) fail(f->line, n.type + "." + name + " is not finite");
    return std::vector<double>(f->numbers.begin(), f->numbers.end());
  }

  bool boolean(const VNode& n, const char* name, bool def) {
    const Field* f = n.field(name);
    if (!f) return def;
    if (f->words.size() != 1 || !f->numbers.empty() || (f->words[0] != "TRUE" && f->words[0] != "FALSE")) {
      fail(f->line, n.type + "." + name + " must be TRUE or FALSE");
    }
    return f->words[0] == "TRUE";
  }

  Xform transform_of(const VNode& n) {
    const auto t = numbers(n, "translation", 3, {0, 0, 0});
    const auto r = numbers(n, "rotation", 4, {0, 0, 1, 0});
    const auto s = numbers(n, "scale", 3, {1, 1, 1});
    const auto so = numbers(n, "scaleOrientation", 4, {0, 0, 1, 0});
    const auto c = numbers(n, "center", 3, {0, 0, 0});
    // VRML97 6.52: T x C x R x SR x S x -SR x -C
    return Xform::translate(t[0], t[1], t[2]) * Xform::translate(c[0], c[1], c[2]) *
           Xform::axis_angle(r[0], r[1], r[2], r[3]) * Xform::axis_angle(so[0], so[1], so[2], so[3]) *
           Xform::scale(s[0], s[1], s[2]) * Xform::axis_angle(so[0], so[1], so[2], -so[3]) *
           Xform::translate(-c[0], -c[1], -c[2]);
  }

  void children(const VNode& n, const char* name, const Xform& x, int depth) {
    if (const Field* f = n.field(name))
      for (const NodePtr& c : f->nodes) visit(c, x, depth + 1);
  }

  void visit(const NodePtr& np, const Xform& x, int depth) {
    if (!np || np->skipped) return;
    const VNode& n = *np;
    check_depth(depth, n.line);
    const std::string& t = n.type;
    if (t == "Transform") {
      children(n, "children", x * transform_of(n), depth);
    } else if (t == "Group" || t == "Anchor" || t == "Collision") {
      children(n, "children", x, depth);
    } else if (t == "Billboard") {
      notices_.add("Billboard node", "line " + std::to_string(n.line), "ignored the rotation of",
                   "Billboard nodes");
      children(n, "children", x, depth);
    } else if (t == "Switch") {
      const Field* which = n.field("whichChoice");
      int64_t k = -1;
      if (which) {
        // VRML97: whichChoice is an SFInt32, so a 32-bit integer (this also
        // keeps the conversion below defined for any number the file holds).
        const bool one = which->numbers.size() == 1;
        const double w = one ? which->numbers[0] : 0;
        if (!one || w != std::floor(w) || w < -2147483648.0 || w > 2147483647.0) {
          fail(which->line, "Switch.whichChoice needs one integer from -2147483648 to 2147483647 (an SFInt32)");
        }
        k = int64_t(w);
      }
      const Field* choice = n.field("choice");
      if (choice && k >= 0 && uint64_t(k) < choice->nodes.size()) visit(choice->nodes[size_t(k)], x, depth + 1);
    } else if (t == "LOD") {
      const Field* level = n.field("level");
      if (level && !level->nodes.empty()) {
        if (level->nodes.size() > 1) {
          notices_.add("LOD node", "line " + std::to_string(n.line), "used the first (most detailed) level of",
                       "LOD nodes");
        }
        visit(level->nodes[0], x, depth + 1);
      }
    } else if (t == "Shape") {
      const Field* g = n.field("geometry");
      if (!g || g->nodes.empty() || !g->nodes[0]) return;
      const VNode& geom = *g->nodes[0];
      if (geom.type == "IndexedFaceSet") {
        face_set(geom, x);
      } else if (!geom.skipped) {
        notices_.add(geom.type + " node in Shape.geometry (not a geometry node)", "line " + std::to_string(geom.line),
                     "skipped", geom.type + " nodes in Shape.geometry (not geometry nodes)");
      }
      // Skipped geometry (Box, Sphere, ...) already has its notice.
    } else {
      notices_.add(t + " node outside a Shape", "line " + std::to_string(n.line), "skipped",
                   t + " nodes outside a Shape");
    }
  }

  void face_set(const VNode& ifs, const Xform& x) {
    const std::string at = "IndexedFaceSet at line " + std::to_string(ifs.line);
    const Field* cf = ifs.field("coord");
    if (!cf || cf->nodes.empty() || !cf->nodes[0]) {
      notices_.add("IndexedFaceSet without coord", "line " + std::to_string(ifs.line));
      return;
    }
    const VNode& coord = *cf->nodes[0];
    if (coord.type != "Coordinate") fail(cf->line, at + ": coord must be a Coordinate node, not " + coord.type);
    if (coord.skipped) fail(cf->line, at + ": coord refers to a Coordinate inside a skipped (PROTO or unknown) node");
    const Field* pf = coord.field("point");
    static const Field empty_field;
    const Field& pts = pf ? *pf : empty_field;
    if (pts.bad_number || !pts.words.empty() || !pts.nodes.empty() || pts.numbers.size() % 3 != 0) {
      fail(pts.line, "Coordinate.point must be a list of 3D points (numbers, a multiple of 3)");
    }
    const size_t np = pts.numbers.size() / 3;
    const Field* idxf = ifs.field("coordIndex");
    if (!idxf) {
      notices_.add("IndexedFaceSet without coordIndex", "line " + std::to_string(ifs.line));
      return;
    }
    if (idxf->bad_number || !idxf->words.empty() || !idxf->nodes.empty()) {
      fail(idxf->line, "IndexedFaceSet.coordIndex must be a list of integers");
    }
    const bool ccw = boolean(ifs, "ccw", true);
    const auto& ci = idxf->numbers;

    for (size_t i = 0; i < ci.size(); ++i) {
      const double v = ci[i];
      if (v == -1) continue;
      if (v != std::floor(v) || v < 0 || v >= double(np)) {
        fail(idxf->line_of_number(i), at + ": coordIndex entry " + std::to_string(i) + " (" + shortest(v) +
                                          ") is out of range: the Coordinate has " + std::to_string(np) + " points");
      }
    }
    // Every point of the Coordinate becomes a vertex (as VTK counts them),
    // once per Coordinate node and transform: face sets sharing a
    // Coordinate (coord USE) under the same transform share its vertices.
    auto& placed = placed_[&coord];
    const Placement* reuse = nullptr;
    for (const Placement& pl : placed)
      if (pl.xform.m == x.m) reuse = &pl;
    // Budget against USE expansion: at most 64x the file's own geometry.
    emitted_ += ci.size() + (reuse ? 0 : np);
    if (emitted_ > 64 * (uint64_t(text_.size()) + 1024)) {
      fail(ifs.line, "USE instancing expands the file to more geometry than the importer allows");
    }
    if (reuse) {
      sink_->reuse_part(reuse->base, x, !ccw);
    } else {
      placed.push_back({x, sink_->begin_part(x, !ccw, np, at)});
      for (size_t p = 0; p < np; ++p) sink_->vertex(pts.numbers[3 * p], pts.numbers[3 * p + 1], pts.numbers[3 * p + 2], at);
    }
    sink_->reserve_triangles(ci.size() / 2);  // a hint: a triangle takes 4 entries, a quad's two 5
    std::vector<uint32_t> poly;
    auto flush = [&](size_t i) {
      if (poly.empty()) return;
      if (poly.size() < 3) {
        notices_.add("face with fewer than 3 vertices", "line " + std::to_string(idxf->line_of_number(i)), "skipped",
                     "faces with fewer than 3 vertices");
      } else {
        sink_->polygon(poly.data(), poly.size());
      }
      poly.clear();
    };
    for (size_t i = 0; i < ci.size(); ++i) {
      if (ci[i] == -1) {
        flush(i);
      } else {
        poly.push_back(uint32_t(ci[i]));
      }
    }
    flush(ci.empty() ? 0 : ci.size() - 1);  // the last polygon may lack its -1
  }

  static std::string shortest(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
  }

  const std::string& text_;
  const std::string& name_;
  Lexer* lex_ = nullptr;
  std::unordered_map<std::string, NodePtr> defs_;
  std::set<std::string> protos_;
  Notices notices_;
  ImportedMesh* out_ = nullptr;
  MeshSink* sink_ = nullptr;
  uint64_t emitted_ = 0;
  struct Placement {
    Xform xform;
    uint32_t base;
  };
  std::map<const VNode*, std::vector<Placement>> placed_;
};

}  // namespace

ImportedMesh read_vrml_text(const std::string& text, const std::string& name) {
  return VrmlParser(text, name).parse();
}

ImportedMesh read_vrml(const std::string& path) {
  const std::vector<uint8_t> bytes = isc::detail::read_whole_file(path);
  const std::string text(bytes.begin(), bytes.end());
  return read_vrml_text(text, path);
}

}  // namespace isc::convert::detail
