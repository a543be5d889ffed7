#include "sphswe/io/json_writer.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace sphswe {

JsonObject& JsonObject::set_value(std::string_view key, Value value) {
  for (auto& [name, existing] : members_)
    if (name == key) {
      existing = std::move(value);
      return *this;
    }
  members_.emplace_back(std::string(key), std::move(value));
  return *this;
}

JsonObject& JsonObject::set(std::string_view key, std::string_view value) { return set_value(key, std::string(value)); }
JsonObject& JsonObject::set(std::string_view key, bool value) { return set_value(key, value); }
JsonObject& JsonObject::set(std::string_view key, double value) { return set_value(key, value); }
JsonObject& JsonObject::set_null(std::string_view key) { return set_value(key, nullptr); }
JsonObject& JsonObject::set_object(std::string_view key, const JsonObject& value) {
  return set_value(key, std::make_shared<const JsonObject>(value));
}

bool JsonObject::contains(std::string_view key) const noexcept {
  for (const auto& member : members_)
    if (member.first == key) return true;
  return false;
}

std::string json_quote(std::string_view s) {
  static constexpr char hex[] = "0123456789abcdef";
  std::string out;
  out.reserve(s.size() + 2);
  out += '"';
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default: {
        const auto byte = static_cast<unsigned char>(c);
        if (byte < 0x20) {
          out += "\\u00";
          out += hex[byte >> 4];
          out += hex[byte & 0xF];
        } else {
          out += c;
        }
      }
    }
  }
  out += '"';
  return out;
}

namespace {

template <typename T>
void append_number(std::string& out, T value) {
  char buffer[32];
  // to_chars without a precision gives the shortest text that round-trips exactly.
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

void newline_and_indent(std::string& out, int indent, int depth) {
  if (indent < 0) return;
  out += '\n';
  out.append(static_cast<std::size_t>(indent) * static_cast<std::size_t>(depth), ' ');
}

}  // namespace

void JsonObject::dump_to(std::string& out, int indent, int depth) const {
  if (members_.empty()) {
    out += "{}";
    return;
  }
  out += '{';
  bool first = true;
  for (const auto& [key, value] : members_) {
    if (!first) out += ',';
    first = false;
    newline_and_indent(out, indent, depth + 1);
    out += json_quote(key);
    out += indent < 0 ? ":" : ": ";
    std::visit(
        [&](const auto& v) {
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, std::nullptr_t>) {
            out += "null";
          } else if constexpr (std::is_same_v<V, bool>) {
            out += v ? "true" : "false";
          } else if constexpr (std::is_same_v<V, double>) {
            if (std::isfinite(v))
              append_number(out, v);
            else
              out += "null";  // JSON has no NaN or infinity
          } else if constexpr (std::is_same_v<V, std::string>) {
            out += json_quote(v);
          } else if constexpr (std::is_same_v<V, std::shared_ptr<const JsonObject>>) {
            v->dump_to(out, indent, depth + 1);
          } else {
            append_number(out, v);
          }
        },
        value);
  }
  newline_and_indent(out, indent, depth);
  out += '}';
}

std::string JsonObject::dump(int indent) const {
  std::string out;
  dump_to(out, indent, 0);
  return out;
}

void JsonObject::write_atomically(const std::filesystem::path& path, int indent) const {
  write_text_atomically(path, dump(indent) + '\n');
}

void write_text_atomically(const std::filesystem::path& path, std::string_view content) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  auto fail = [&](const std::string& what) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error("cannot write '" + path.string() + "': " + what);
  };
  {
    std::ofstream file(tmp, std::ios::binary | std::ios::trunc);
    if (!file) fail("cannot create '" + tmp.string() + "'");
    file.write(content.data(), static_cast<std::streamsize>(content.size()));
    file.close();
    if (!file) fail("write to '" + tmp.string() + "' failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) fail("rename from '" + tmp.string() + "' failed: " + ec.message());
}

}  // namespace sphswe
