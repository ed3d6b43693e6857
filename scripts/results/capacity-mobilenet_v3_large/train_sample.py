"""A fixed random sample of 1,500 training images (seed 0): top-1 on images a model trained on.

python train_sample.py DATA/generation.json OUT.json   # writes {"images": [ids]}
"""

import json
import random
import sys

generation, out = sys.argv[1], sys.argv[2]
train = json.load(open(generation))["splits"]["train_images"]
sample = sorted(random.Random(0).sample(train, 1500))
json.dump({"images": sample}, open(out, "w"))
