#pragma once
// Tiles by complete key (see include/filmcomp/cache.h). An entry is pinned while requests of
// running renders still need it: each request's demand pass counts the uses it will make, and
// pins the entry by that many; each use releases one, and a request that ends gives back what it
// did not use (a tile another render computed first, or a failed render). Unpinned entries stay
// while the tiles held fit the byte budget, least recently released going first. So the cache
// holds at most max(budget, what running renders still need).
#include <filmcomp/cache.h>
#include <filmcomp/image.h>

#include <tbb/collaborative_call_once.h>

#include <atomic>
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <unordered_map>

namespace filmcomp::engine {

struct TileKey {
    uint64_t nodeKey = 0;  // the node's complete key in this render
    int tx = 0, ty = 0;
    friend bool operator==(const TileKey& a, const TileKey& b) {
        return a.nodeKey == b.nodeKey && a.tx == b.tx && a.ty == b.ty;
    }
};

struct TileKeyHash {
    size_t operator()(const TileKey& k) const {
        uint64_t h = k.nodeKey ^ (uint64_t(uint32_t(k.tx)) * 0x9E3779B97F4A7C15ull);
        h ^= uint64_t(uint32_t(k.ty)) * 0xC2B2AE3D27D4EB4Full;
        return size_t(h ^ (h >> 29));
    }
};

using TilePtr = std::shared_ptr<const ImageBuffer>;

struct CacheEntry {
    tbb::collaborative_once_flag once;
    TilePtr tile;                 // set inside `once`
    std::atomic<bool> computed{false};  // `tile` is set (read without the once flag)
    std::atomic<long> pendingUses{0};   // all running requests' together
    size_t chargedBytes = 0;      // its part of the held bytes: 0 for a forwarded tile (shared memory)
    std::list<TileKey>::iterator lruPosition;
    bool inLru = false;
};

class TileCache {
public:
    explicit TileCache(size_t budgetBytes) : budget_(budgetBytes) {}

    // The entry for `key`, created when absent, pinned by `uses` more. Shared so that eviction
    // cannot pull it away from a thread that is using it.
    std::shared_ptr<CacheEntry> pin(const TileKey& key, long uses);
    // Gives back `uses` pins of `entry`; unpinned entries join the LRU (or go, if never computed).
    void unpin(const TileKey& key, const std::shared_ptr<CacheEntry>& entry, long uses);
    // `entry` now holds a newly computed tile of `bytes` (forwarded tiles share memory: 0).
    void added(CacheEntry& entry, size_t bytes);

    size_t budget() const;
    void setBudget(size_t bytes);
    size_t heldBytes() const;
    void clear();

private:
    // Drops least recently released tiles while over budget (or all of them); caller holds mutex_.
    void evict(bool everything = false);

    mutable std::mutex mutex_;
    size_t budget_;
    size_t heldBytes_ = 0;  // every computed tile in the map
    std::unordered_map<TileKey, std::shared_ptr<CacheEntry>, TileKeyHash> entries_;
    std::list<TileKey> lru_;  // front = least recently released
};

}  // namespace filmcomp::engine

namespace filmcomp {
struct Cache::Impl {
    explicit Impl(size_t budget) : tiles(budget) {}
    engine::TileCache tiles;
};
}  // namespace filmcomp
