from conftest import deal_slow_first


def test_the_slow_tests_are_dealt_to_the_front_of_each_workers_share():
    names = [f"test_{i}" for i in range(10)]
    slow = ("test_7", "test_3", "test_9")  # slowest first
    # worksteal: worker 0 takes the first 5, worker 1 the other 5
    assert deal_slow_first(names, slow, 2) == [7, 9, 0, 1, 2, 3, 4, 5, 6, 8]
    assert deal_slow_first(names, slow, 1) == [7, 3, 9, 0, 1, 2, 4, 5, 6, 8]
    assert deal_slow_first(names, (), 3) == list(range(10))
    # more slow tests than a share holds, and workers without a test: every test once
    for names, slow, workers in ((["a", "b", "c"], ("a", "b", "c"), 2), (["a", "b"], ("b",), 4), ([], ("a",), 2)):
        assert sorted(deal_slow_first(names, slow, workers)) == list(range(len(names)))
