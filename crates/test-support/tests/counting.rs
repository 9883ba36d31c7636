//! The counting allocator counts this thread's allocations and no other thread's.

use test_support::alloc::{allocations, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn allocations_on_this_thread_are_counted_and_other_threads_are_not() {
    let before = allocations();
    let v = std::hint::black_box(vec![1u8; 16]);
    assert_eq!(allocations(), before + 1);
    let mut w = std::hint::black_box(Vec::<u64>::with_capacity(1));
    w.extend_from_slice(&[1, 2, 3, 4, 5, 6, 7, 8, 9]); // a reallocation
    assert_eq!(allocations(), before + 3);
    drop((v, w));
    // 1000 allocations on another thread: counted there, not here (spawning and joining
    // allocate a few times on this thread).
    let here = allocations();
    let there = std::thread::spawn(|| {
        let start = allocations();
        for k in 0..1000 {
            drop(std::hint::black_box(vec![0u8; 16 + k]));
        }
        allocations() - start
    })
    .join()
    .unwrap();
    assert_eq!(there, 1000);
    assert!(allocations() - here < 100, "{}", allocations() - here);
}
