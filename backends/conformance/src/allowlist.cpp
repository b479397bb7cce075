#include <squall/conformance.h>

#include <cctype>

namespace squall::conformance {

// Defined in the configured allowlist_text.cpp: validation-allowlist.txt as it was at build time.
extern const char* const kAllowListText;

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

bool isIdChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
}

}  // namespace

std::vector<AllowedMessage> parseAllowList(std::string_view text, std::string_view fileName) {
  std::vector<AllowedMessage> list;
  size_t lineNo = 0;
  while (!text.empty()) {
    ++lineNo;
    const size_t eol = text.find('\n');
    std::string_view line = text.substr(0, eol);
    text = eol == std::string_view::npos ? std::string_view{} : text.substr(eol + 1);
    const size_t hash = line.find('#');
    const std::string_view id = trim(line.substr(0, hash));
    if (id.empty()) continue;  // blank or comment
    const std::string_view reason = hash == std::string_view::npos ? std::string_view{} : trim(line.substr(hash + 1));
    const std::string where = std::string(fileName) + ":" + std::to_string(lineNo);
    for (char c : id)
      if (!isIdChar(c))
        throw Error(where + ": '" + std::string(id) + "' is not a message id (one id per line, then '# reason')");
    if (reason.empty()) throw Error(where + ": allow-list entry '" + std::string(id) + "' has no '# reason'");
    list.push_back({std::string(id), std::string(reason)});
  }
  return list;
}

const std::vector<AllowedMessage>& validationAllowList() {
  static const std::vector<AllowedMessage> list = parseAllowList(kAllowListText, "validation-allowlist.txt");
  return list;
}

bool isAllowed(std::string_view message, std::span<const AllowedMessage> list) {
  message = trim(message);
  for (const auto& entry : list) {
    // A message starts with its id; the id must end there (VUID-x-1 does not allow VUID-x-10).
    if (message.starts_with(entry.id) &&
        (message.size() == entry.id.size() || !isIdChar(message[entry.id.size()])))
      return true;
  }
  return false;
}

}  // namespace squall::conformance
