// A CSV table defined once as a list of columns, each a name and how to get its field
// from a row: the header and every row come from the same list, so they cannot disagree.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace forage::results {

template <class Row>
class Table {
 public:
  using Getter = std::function<std::string(const Row&)>;

  void Column(std::string name, Getter value) {
    columns_.emplace_back(std::move(name), std::move(value));
  }
  std::string Header() const {
    std::string out;
    for (const auto& [name, value] : columns_) out += (out.empty() ? "" : ",") + name;
    return out + "\n";
  }
  std::string Line(const Row& row) const {
    std::string out;
    for (size_t i = 0; i < columns_.size(); ++i) out += (i ? "," : "") + columns_[i].second(row);
    return out + "\n";
  }

 private:
  std::vector<std::pair<std::string, Getter>> columns_;
};

}  // namespace forage::results
