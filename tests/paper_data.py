"""The paper's published tube (Section Result) and the repository paths the tests use."""

from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CONFIG_PATH = REPO / "config" / "config.yaml"
PUBLISHED_PATH = REPO / "reference" / "paper_published.json"

T_C = 7.5
PUBLISHED_C = [
    [1.500, 1.554, 1.928, 2.581, 3.219, 3.694, 4.196, 5.000],
    [0.500, 1.315, 1.956, 2.528, 3.288, 4.251, 4.988, 5.000],
]
PUBLISHED_W = [[0.400, 0.400, 0.399, 0.400, 0.400, 0.399, 0.401, 0.400]] * 2
