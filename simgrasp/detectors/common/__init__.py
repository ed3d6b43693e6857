"""The skeleton every learned detector family shares: network input, checkpoint file,
training images and held-out evaluation."""
