"""``python -m bcead.docs --write | --check``: every generator of :mod:`bcead.docs` at once."""

import sys

from bcead.docs import datasets, odometry, readme, real_data

if __name__ == "__main__":
    sys.exit(max(datasets.main(sys.argv[1:]), readme.main(sys.argv[1:]),
                 real_data.main(sys.argv[1:]), odometry.main(sys.argv[1:])))
