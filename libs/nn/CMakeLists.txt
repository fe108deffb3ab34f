# rdip::nn — see issue 3 (placeholder until the library lands)
