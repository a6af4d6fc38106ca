#pragma once
// Computed tiles kept between renders, shared by every Engine that is given the same cache (a
// viewer and a render, the frames of a sequence, a Python session's renders). A tile is found
// again by its complete key: the node's parameters, the keys of its inputs, the settings it reads,
// the identity of the files it reads (path, size, modification time, checked every render) and
// the tile size. So after an edit only the tiles downstream of it are computed again, and a
// changed file is never served from tiles made before.
#include <filmcomp/api.h>
#include <cstddef>
#include <memory>

namespace filmcomp {

class FILMCOMP_API Cache {
public:
    // `budgetBytes`: tile memory kept once no running render needs it (least recently used go
    // first). While renders run the cache also holds what they still need, whatever the budget.
    explicit Cache(size_t budgetBytes);
    ~Cache();
    Cache(const Cache&) = delete;
    Cache& operator=(const Cache&) = delete;

    // The process-wide cache (1 GiB) that Engines use when RenderOptions::cache is not given.
    static const std::shared_ptr<Cache>& process();

    size_t budgetBytes() const;
    void setBudgetBytes(size_t bytes);  // evicts at once what no render holds beyond it
    size_t heldBytes() const;
    void clear();  // drops every tile no running render holds

    struct Impl;  // engine/tile_cache.h
    Impl& impl() { return *impl_; }

private:
    std::unique_ptr<Impl> impl_;
};

}  // namespace filmcomp
