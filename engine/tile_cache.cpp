#include "engine/tile_cache.h"

namespace filmcomp::engine {

std::shared_ptr<CacheEntry> TileCache::pin(const TileKey& key, long uses) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto& slot = entries_[key];
    if (!slot) slot = std::make_shared<CacheEntry>();
    if (slot->inLru) {
        // Wanted again: pinned until released, so it leaves the eviction order.
        lru_.erase(slot->lruPosition);
        slot->inLru = false;
    }
    slot->pendingUses.fetch_add(uses);
    return slot;
}

void TileCache::unpin(const TileKey& key, const std::shared_ptr<CacheEntry>& entry, long uses) {
    if (entry->pendingUses.fetch_sub(uses) > uses) return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (entry->inLru || entry->pendingUses.load() > 0) return;
    auto it = entries_.find(key);
    if (it == entries_.end() || it->second != entry) return;
    if (!entry->computed.load()) {
        // Demanded but never computed (a failed or cancelled render, or one that found it
        // computed by another): nothing to keep.
        entries_.erase(it);
        return;
    }
    entry->lruPosition = lru_.insert(lru_.end(), key);
    entry->inLru = true;
    evict();
}

void TileCache::added(CacheEntry& entry, size_t bytes) {
    std::lock_guard<std::mutex> lock(mutex_);
    entry.chargedBytes = bytes;
    heldBytes_ += bytes;
    evict();
}

size_t TileCache::budget() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return budget_;
}

void TileCache::setBudget(size_t bytes) {
    std::lock_guard<std::mutex> lock(mutex_);
    budget_ = bytes;
    evict();
}

size_t TileCache::heldBytes() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return heldBytes_;
}

void TileCache::clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    evict(true);
}

void TileCache::evict(bool everything) {
    while ((everything || heldBytes_ > budget_) && !lru_.empty()) {
        auto it = entries_.find(lru_.front());
        heldBytes_ -= it->second->chargedBytes;
        entries_.erase(it);
        lru_.pop_front();
    }
}

}  // namespace filmcomp::engine

namespace filmcomp {

Cache::Cache(size_t budgetBytes) : impl_(std::make_unique<Impl>(budgetBytes)) {}
Cache::~Cache() = default;

const std::shared_ptr<Cache>& Cache::process() {
    static const std::shared_ptr<Cache> cache = std::make_shared<Cache>(size_t(1) << 30);
    return cache;
}

size_t Cache::budgetBytes() const { return impl_->tiles.budget(); }
void Cache::setBudgetBytes(size_t bytes) { impl_->tiles.setBudget(bytes); }
size_t Cache::heldBytes() const { return impl_->tiles.heldBytes(); }
void Cache::clear() { impl_->tiles.clear(); }

}  // namespace filmcomp
