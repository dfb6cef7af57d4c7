"""Hand-built problems and skeletons for the learning tests (no simulator, no pretrained encoders)."""

from pathlib import Path

import numpy as np
import torch

from pigi_sapien.domain.problem import Problem
from pigi_sapien.domain.terms import Skeleton
from pigi_sapien.learning.batch import ProblemInputs
from pigi_sapien.planning.forbid_search import ForbidSearch
from tests.domain.builders import L, one_door_problem


def problem(door_open: bool = False) -> Problem:
    return one_door_problem(goal=(L("In", "cheese1", "fridge1:space1"),), door_open=door_open, cheese=True)


def skeletons(p: Problem, k: int = 12) -> list[Skeleton]:
    return ForbidSearch(p, max_length=12).next_batch(k)


def inputs(p: Problem, size: int = 16, seed: int = 0) -> ProblemInputs:
    """Random 'crop features' (2 views) per object, so image paths are exercised without an encoder."""
    rng = np.random.default_rng(seed)
    return ProblemInputs(p, {o.name: rng.normal(size=(2, size)).astype(np.float32) for o in p.objects})


def tiny_clip(folder: Path) -> Path:
    """A real (randomly initialised) CLIP checkpoint, tiny, saved the way Hugging Face saves any: what a
    user's local CLIP folder holds, without a download. A character-level tokenizer, projection size 16."""
    import string

    from transformers import CLIPConfig, CLIPModel, CLIPTokenizer

    vocab = {"<|startoftext|>": 0, "<|endoftext|>": 1}
    for c in string.ascii_lowercase + string.digits + string.punctuation:
        vocab[c] = len(vocab)
        vocab[c + "</w>"] = len(vocab)
    small = {"hidden_size": 32, "intermediate_size": 64, "num_hidden_layers": 1, "num_attention_heads": 2}
    text = {**small, "vocab_size": len(vocab), "bos_token_id": 0, "eos_token_id": 1, "pad_token_id": 1}
    config = CLIPConfig(text_config=text, vision_config={**small, "image_size": 32, "patch_size": 8}, projection_dim=16)
    torch.manual_seed(0)
    CLIPModel(config).save_pretrained(folder)
    CLIPTokenizer(vocab=vocab, merges=[]).save_pretrained(folder)
    return folder
