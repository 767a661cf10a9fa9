"""A tiny randomly initialised SAM 3 and a word-level tokenizer, built locally (no download)."""

from __future__ import annotations

from typing import Any

VOCAB = ["[PAD]", "[UNK]", "road", "parking", "lot", "building", "red", "green", "blue", "grass"]


def tiny_tokenizer() -> Any:
    """A word-level fast tokenizer over :data:`VOCAB`."""
    from tokenizers import Tokenizer, models, pre_tokenizers
    from transformers import PreTrainedTokenizerFast

    tok = Tokenizer(models.WordLevel({w: i for i, w in enumerate(VOCAB)}, unk_token="[UNK]"))
    tok.pre_tokenizer = pre_tokenizers.Whitespace()
    return PreTrainedTokenizerFast(tokenizer_object=tok, pad_token="[PAD]", unk_token="[UNK]")


def tiny_sam3(seed: int = 0, image_size: int = 56) -> Any:
    """A ~0.3 M-parameter Sam3Model of the real class, random weights, 56 px input."""
    import torch
    from transformers import (
        CLIPTextConfig,
        Sam3Config,
        Sam3Model,
        Sam3VisionConfig,
        Sam3ViTConfig,
    )

    h = 32
    side = image_size // 14 * 4  # the FPN's finest level: 4x the patch grid
    vit = Sam3ViTConfig(
        hidden_size=h, intermediate_size=64, num_hidden_layers=2, num_attention_heads=2,
        image_size=image_size, patch_size=14, window_size=2, global_attn_indexes=[1],
        pretrain_image_size=28,
    )  # fmt: skip
    cfg = Sam3Config(
        vision_config=Sam3VisionConfig(
            backbone_config=vit, fpn_hidden_size=h,
            backbone_feature_sizes=[[side, side], [side // 2, side // 2], [side // 4, side // 4]],
        ),
        text_config=CLIPTextConfig(
            vocab_size=len(VOCAB), hidden_size=h, intermediate_size=64, num_hidden_layers=1,
            num_attention_heads=2, projection_dim=h, max_position_embeddings=32,
            bos_token_id=0, eos_token_id=0, pad_token_id=0,
        ),
        geometry_encoder_config={"hidden_size": h, "num_layers": 1, "num_attention_heads": 2, "intermediate_size": 64},
        detr_encoder_config={"hidden_size": h, "num_layers": 1, "num_attention_heads": 2, "intermediate_size": 64},
        detr_decoder_config={"hidden_size": h, "num_layers": 1, "num_queries": 5, "num_attention_heads": 2, "intermediate_size": 64},
        mask_decoder_config={"hidden_size": h, "num_attention_heads": 2},
    )  # fmt: skip
    torch.manual_seed(seed)
    return Sam3Model(cfg).eval()
